"""Convex decomposition with CoACD: the one stack the CoACD segmenter and the harness call.

- :mod:`~handlegrasp.decomposition.runner`: CoACD once, in a child process with a time limit
  (:mod:`~handlegrasp.decomposition._child`), a crash or time-out raised as a
  :class:`DecompositionError`;
- :mod:`~handlegrasp.decomposition.prepare`: the harness's preparation of a mesh (small and
  watertight), run inside the child;
- :mod:`~handlegrasp.decomposition.simplify`: the mesh simplifiers (vertex clustering,
  manifold3d passes);
- :mod:`~handlegrasp.decomposition.cache`: the on-disk cache and its key;
- :mod:`~handlegrasp.decomposition.result`: :class:`Decomposition` and
  :class:`DecompositionError`.

Numpy only at import; coacd, manifold3d, trimesh and scipy load where they are used, and
MuJoCo never. The retry and fallback policies stay with the callers
(:class:`handlegrasp.segmentation.coacd_parts.CoacdSegmenter`, ``envs.decompose``).
"""

from __future__ import annotations

from handlegrasp.decomposition.cache import (
    CACHE_VERSION,
    TOOLS,
    cache_key,
    default_cache_dir,
    read_cache,
    solid_hulls,
    tool_versions,
    write_cache,
)
from handlegrasp.decomposition.result import METHODS, Decomposition, DecompositionError
from handlegrasp.decomposition.runner import ChildFailed, ChildTimeout, run_child, split_hulls
from handlegrasp.decomposition.simplify import (
    CLUSTER_GROWTH,
    cluster_simplify,
    cluster_vertices,
    shrink,
    simplify,
)

__all__ = [
    "CACHE_VERSION", "CLUSTER_GROWTH", "METHODS", "TOOLS", "ChildFailed", "ChildTimeout",
    "Decomposition", "DecompositionError", "cache_key", "cluster_simplify", "cluster_vertices",
    "default_cache_dir", "read_cache", "run_child", "shrink", "simplify", "solid_hulls",
    "split_hulls", "tool_versions", "write_cache",
]
