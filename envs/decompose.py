"""Convex decomposition of a mesh with CoACD: in a child process, cached on disk, never silent.

CoACD takes seconds per mesh (minutes on big ones) and can abort the whole process with a C++
assertion, so :func:`decompose`

1. looks the result up in the library's on-disk cache (:mod:`handlegrasp.decomposition.cache`),
   keyed by a hash of the mesh, the parameters and the versions of the tools that make a
   decomposition (:data:`TOOLS`), so an upgrade recomputes;
2. otherwise, in the library's child process with a time limit
   (:func:`handlegrasp.decomposition.run_child`, preparation by
   :func:`handlegrasp.decomposition.prepare.prepare`), brings the mesh
   to about ``simplify_faces`` faces *watertight* (manifold3d; voxel-remeshed first when it is
   not watertight) and runs CoACD without its own remeshing, which on an open mesh makes ~100k
   faces and takes minutes; what was done is recorded in :attr:`Decomposition.prepared`;
3. retries with another seed when the child crashes or times out, and only then falls back to
   the convex hull of the whole mesh, recording the fallback and the errors in the
   :class:`Decomposition` (or raises :class:`~handlegrasp.decomposition.DecompositionError` when the
   fallback is not allowed). A fallback is never written to the on-disk cache: another
   process tries CoACD again. Within one process it is remembered (:data:`_FALLBACKS`) and
   returned to later calls that allow a fallback, so the trials of an object whose CoACD run
   failed (each warned and recorded) do not each spend ``coacd_timeout`` again.
"""

from __future__ import annotations

import sys
import time
import warnings
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from envs.config import TrialConfig
from handlegrasp.decomposition import (
    TOOLS,
    Decomposition,
    DecompositionError,
    cache_key,
    cluster_vertices,
    default_cache_dir,
    read_cache,
    run_child,
    solid_hulls,
    tool_versions,
    write_cache,
)
from handlegrasp.decomposition.prepare import CLUSTER_ROUNDS
from handlegrasp.errors import HandleGraspWarning, InputError

__all__ = ["Decomposition", "DecompositionFallbackWarning", "decompose", "cache_dir", "simplify",
           "tool_versions", "fallback_message", "warn_fallback", "TOOLS"]

# this process's fallbacks by cache key and the time and attempts CoACD was given (never written
# to disk; see the module docstring): a caller who allows CoACD longer or more tries retries
_FALLBACKS: dict[tuple[str, float, int], Decomposition] = {}


class DecompositionFallbackWarning(HandleGraspWarning, UserWarning):
    """The scene's object is ONE convex hull of the whole mesh because CoACD failed
    (``Decomposition.fallback``): every concavity is filled (a mug's handle loop), so the trial
    does not test the grasp that was planned. Issued when a scene is loaded (so by
    :func:`envs.run_trial` too) and recorded in ``TrialResult.fallback``; escalate it with
    ``warnings.simplefilter("error", DecompositionFallbackWarning)``."""


def fallback_message(mesh: str, decomposition: Decomposition) -> str:
    """The text of a :class:`DecompositionFallbackWarning`: which mesh, why (the recorded
    CoACD errors) and what it means."""
    why = "; ".join(decomposition.errors) or "no error was recorded"
    return (f"CoACD failed on {mesh}, so ONE convex hull of the whole mesh stands in "
            f"for the object: its concavities (a handle's loop) are filled and the trial does "
            f"not test the planned grasp. CoACD errors: {why}")


_ENVS_DIR = str(Path(__file__).resolve().parent)


def _mesh_label(mesh_or_path: Any, mesh: Any) -> str:
    """How a warning names a mesh: its path, else its file name, else its size (the
    decomposition's cache key is added by the caller where it helps)."""
    if isinstance(mesh_or_path, str | PathLike):
        return str(mesh_or_path)
    meta = getattr(mesh_or_path, "metadata", None) or {}  # the caller's own mesh's names
    for key in ("file_path", "file_name", "name"):
        if meta.get(key):
            return str(meta[key])
    faces = getattr(mesh, "faces", None)
    return f"a mesh of {0 if faces is None else len(faces)} faces"


def _stacklevel() -> int:
    """The ``stacklevel`` that points a warning at the first caller outside ``envs``."""
    level, frame = 1, sys._getframe(1)  # noqa: SLF001 - the frame of the function that warns
    while frame is not None and frame.f_code.co_filename.startswith(_ENVS_DIR):
        level, frame = level + 1, frame.f_back
    return level


def warn_fallback(mesh_or_path: Any, mesh: Any, decomposition: Decomposition) -> None:
    """Issue the :class:`DecompositionFallbackWarning` of a scene loaded from ``mesh_or_path``
    (the caller's mesh or path; ``mesh`` is the loaded mesh), pointed at the first caller
    outside ``envs``."""
    label = f"{_mesh_label(mesh_or_path, mesh)} (decomposition {decomposition.key or 'not cached'})"
    warnings.warn(fallback_message(label, decomposition), DecompositionFallbackWarning,
                  stacklevel=_stacklevel())


def cache_dir(config: TrialConfig | None = None) -> Path:
    """The decomposition cache folder: ``config.cache_dir``, else ``$HANDLEGRASP_CACHE/coacd``,
    else ``~/.cache/handlegrasp/coacd``."""
    if config is not None and config.cache_dir:
        return Path(config.cache_dir).expanduser()
    return default_cache_dir()


def decompose(mesh: trimesh.Trimesh, config: TrialConfig | None = None) -> Decomposition:
    """Decompose ``mesh`` into convex hulls (CoACD, cached; see the module docstring).

    Parameters
    ----------
    mesh
        The object, in its own units (CoACD's threshold is relative to the mesh size).
    config
        Decomposition settings (``coacd_*``, ``simplify_faces``, ``allow_fallback``,
        ``cache_dir``); defaults to ``TrialConfig()``.

    Raises
    ------
    DecompositionError
        When every CoACD attempt failed and ``config.allow_fallback`` is False.
    """
    config = config or TrialConfig()
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(f"decompose needs a non-empty trimesh.Trimesh, got {type(mesh).__name__}")
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    params = config.decomposition_params()
    key = cache_key(vertices, faces, params)
    folder = cache_dir(config)
    path = folder / f"{key}.npz"
    hit = read_cache(path, key)
    if hit is not None:
        return hit
    tried = (key, float(config.coacd_timeout), int(config.coacd_attempts))
    if config.allow_fallback and tried in _FALLBACKS:
        return _FALLBACKS[tried]

    start = time.perf_counter()
    errors: list[str] = []
    result = None
    prepared: dict[str, object] = {}
    attempts = 0
    for attempt in range(config.coacd_attempts):
        attempts += 1
        seed = config.coacd_seed + 7919 * attempt
        try:
            hulls, prepared = _run_child(mesh, params, seed, config.coacd_timeout)
        except DecompositionError as exc:
            errors.append(f"seed {seed}: {exc}")
            continue
        if hulls:
            result = hulls
            break
        errors.append(f"seed {seed}: CoACD returned no usable hull")
        prepared = {}
    method = "coacd"
    if result is None:
        if not config.allow_fallback:
            raise DecompositionError(
                f"CoACD failed {attempts} time(s) and allow_fallback is False: " + "; ".join(errors)
            )
        method = "convex_hull"
        hull = mesh.convex_hull
        result = [(np.asarray(hull.vertices, float), np.asarray(hull.faces, np.int64))]
    dec = Decomposition(
        vertices=tuple(v for v, _ in result),
        faces=tuple(f for _, f in result),
        method=method,
        attempts=attempts,
        seconds=time.perf_counter() - start,
        cached=False,
        errors=tuple(errors),
        key=key,
        prepared=prepared,
    )
    if dec.fallback:
        _FALLBACKS[tried] = dec
    else:
        write_cache(path, dec)
    return dec


def simplify(mesh: trimesh.Trimesh, max_faces: int) -> trimesh.Trimesh:
    """A copy of ``mesh`` with at most about ``max_faces`` faces (for callers that need a small
    mesh; :func:`decompose` prepares its own, watertight, in the child process).

    One route, whatever else is installed, so a mesh simplifies the same way on every machine:
    vertex clustering on a grid (vectorised; coarser than quadric decimation but deterministic
    and keeps the parts CoACD needs). What was done is recorded in ``metadata["simplified"]``
    (``method``, ``faces_in``, ``faces``).
    """
    if len(mesh.faces) <= max_faces:
        return mesh
    v, f, _ = cluster_vertices(np.asarray(mesh.vertices, np.float64), np.asarray(mesh.faces),
                               max_faces, rounds=CLUSTER_ROUNDS)
    out = trimesh.Trimesh(v, f, process=True)
    out.metadata.update(mesh.metadata)
    out.metadata["simplified"] = {
        "method": "vertex_clustering", "faces_in": int(len(mesh.faces)), "faces": len(out.faces),
    }
    return out


def _run_child(
    mesh: trimesh.Trimesh, params: dict[str, object], seed: int, timeout: float
) -> tuple[list[tuple[np.ndarray, np.ndarray]], dict[str, object]]:
    prep = {"max_faces": params["simplify_faces"], "voxels": params["remesh_voxels"]}
    coacd_params = {k: v for k, v in params.items() if k not in ("simplify_faces", "remesh_voxels")}
    coacd_params.update(seed=int(seed), prepare=prep)
    hulls, prepared = run_child(np.asarray(mesh.vertices, np.float64),
                                np.asarray(mesh.faces, np.int64), coacd_params, timeout=timeout,
                                single_thread=True)
    return solid_hulls(hulls), prepared
