"""The on-disk decomposition cache: one ``KEY.npz`` per mesh and parameters.

The key hashes :data:`CACHE_VERSION`, the versions of the tools that make a decomposition
(:data:`TOOLS`, so an upgrade recomputes), the mesh (vertices rounded to 1e-9) and the
parameters. Only CoACD results are written; a corrupt or stale entry reads as a miss.
The folder is ``$HANDLEGRASP_CACHE/coacd``, else ``~/.cache/handlegrasp/coacd``
(:func:`default_cache_dir`); a caller may pass another.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from handlegrasp.decomposition.result import Decomposition
from handlegrasp.decomposition.runner import Hulls, split_hulls
from handlegrasp.errors import InputError

__all__ = ["CACHE_VERSION", "TOOLS", "cache_key", "default_cache_dir", "read_cache",
           "solid_hulls", "tool_versions", "write_cache"]

# 4: the decomposition moved into handlegrasp.decomposition (outputs unchanged; CHANGELOG.md)
CACHE_VERSION = 4
# the packages whose versions can change a decomposition; their versions join the cache key
TOOLS = ("coacd", "manifold3d", "trimesh", "scipy", "numpy")
SOLID_RATIO = 1e-4  # a hull whose smallest spread is below this share of its largest is flat


def default_cache_dir() -> Path:
    """``$HANDLEGRASP_CACHE/coacd``, else ``~/.cache/handlegrasp/coacd``."""
    root = os.environ.get("HANDLEGRASP_CACHE")
    if root:
        return Path(root).expanduser() / "coacd"
    return Path.home() / ".cache" / "handlegrasp" / "coacd"


def tool_versions() -> dict[str, str]:
    """The installed version of each of :data:`TOOLS` (``"missing"`` where not installed)."""
    return dict(_tool_versions())


@functools.cache
def _tool_versions() -> tuple[tuple[str, str], ...]:
    from importlib import metadata

    versions = []
    for name in TOOLS:
        try:
            versions.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            versions.append((name, "missing"))
    return tuple(versions)


def cache_key(vertices: np.ndarray, faces: np.ndarray, params: dict[str, object],
              versions: dict[str, str] | None = None) -> str:
    """The 32-hex-digit key of a mesh ((n, 3) vertices, (m, 3) faces) and its parameters
    (JSON-ready), under ``versions`` (default :func:`tool_versions`)."""
    h = hashlib.sha256()
    h.update(f"v{CACHE_VERSION}".encode())
    h.update(json.dumps(tool_versions() if versions is None else versions,
                        sort_keys=True).encode())
    h.update(np.ascontiguousarray(np.round(vertices, 9)).tobytes())
    h.update(np.ascontiguousarray(faces).tobytes())
    h.update(json.dumps(params, sort_keys=True).encode())
    return h.hexdigest()[:32]


def solid_hulls(hulls: Hulls) -> Hulls:
    """The hulls with at least 4 finite vertices spanning 3-D (not flat), which MuJoCo can
    build."""
    return [(v, f) for v, f in hulls if _solid(v)]


def _solid(v: np.ndarray) -> bool:
    if len(v) < 4 or not np.isfinite(v).all():
        return False
    s = np.linalg.svd(v - v.mean(axis=0), compute_uv=False)
    return bool(s[0] > 0 and s[2] / s[0] > SOLID_RATIO)


def read_cache(path: Path, key: str) -> Decomposition | None:
    """The CoACD decomposition stored at ``path`` (``cached=True``), or None on a miss."""
    if not path.is_file():
        return None
    try:
        with np.load(path) as data:
            meta = json.loads(str(data["meta"]))
            if meta["method"] != "coacd":
                return None  # a fallback is never served from the cache
            hulls = solid_hulls(split_hulls(data))
        return Decomposition(
            vertices=tuple(v for v, _ in hulls),
            faces=tuple(f for _, f in hulls),
            method=meta["method"],
            attempts=0,
            seconds=float(meta["seconds"]),
            cached=True,
            errors=tuple(meta["errors"]),
            key=key,
            prepared=dict(meta.get("prepared", {})),
        )
    except (OSError, ValueError, KeyError, InputError):
        return None  # a corrupt or stale entry is recomputed (and overwritten)


def write_cache(path: Path, dec: Decomposition) -> None:
    """Store ``dec`` at ``path`` atomically; a folder that cannot be written only costs time."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        meta = {
            "method": dec.method, "seconds": dec.seconds, "errors": list(dec.errors),
            "prepared": dec.prepared,
        }
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp.npz")
        os.close(fd)
        np.savez(
            tmp,
            vertices=np.concatenate(dec.vertices),
            faces=np.concatenate(dec.faces),
            vertex_counts=np.array([len(v) for v in dec.vertices], np.int64),
            face_counts=np.array([len(f) for f in dec.faces], np.int64),
            meta=np.array(json.dumps(meta)),
        )
        os.replace(tmp, path)  # atomic: a parallel reader never sees half a file
    except OSError:
        pass  # a read-only cache only costs time
