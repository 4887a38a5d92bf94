"""Convex decomposition of a mesh with CoACD: in a child process, cached on disk, never silent.

CoACD takes seconds per mesh (minutes on big ones) and can abort the whole process with a C++
assertion, so :func:`decompose`

1. looks the result up in an on-disk cache keyed by a hash of the mesh, the parameters and the
   versions of the tools that make a decomposition (:data:`TOOLS`), so an upgrade recomputes;
2. otherwise, in a child process with a time limit (``envs/_coacd_worker.py``), brings the mesh
   to about ``simplify_faces`` faces *watertight* (manifold3d; voxel-remeshed first when it is
   not watertight) and runs CoACD without its own remeshing, which on an open mesh makes ~100k
   faces and takes minutes; what was done is recorded in :attr:`Decomposition.prepared`;
3. retries with another seed when the child crashes or times out, and only then falls back to
   the convex hull of the whole mesh, recording the fallback and the errors in the
   :class:`Decomposition` (or raises :class:`~handlegrasp.errors.DecompositionError` when the
   fallback is not allowed). A fallback is never written to the on-disk cache: another
   process tries CoACD again. Within one process it is remembered (:data:`_FALLBACKS`) and
   returned to later calls that allow a fallback, so the trials of an object whose CoACD run
   failed (each warned and recorded) do not each spend ``coacd_timeout`` again.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from envs.config import TrialConfig
from handlegrasp.errors import DecompositionError, HandleGraspWarning, InputError

__all__ = ["Decomposition", "DecompositionFallbackWarning", "decompose", "cache_dir", "simplify",
           "tool_versions", "fallback_message", "TOOLS"]

CACHE_VERSION = 3
# the packages whose versions can change a decomposition; their versions join the cache key
TOOLS = ("coacd", "manifold3d", "trimesh", "scipy", "numpy")
# this process's fallbacks by cache key and the time and attempts CoACD was given (never written
# to disk; see the module docstring): a caller who allows CoACD longer or more tries retries
_FALLBACKS: dict[tuple[str, float, int], Decomposition] = {}
_WORKER = Path(__file__).with_name("_coacd_worker.py")
METHODS = ("coacd", "convex_hull")


@dataclass(frozen=True)
class Decomposition:
    """Convex parts of a mesh, in the mesh's own coordinates.

    Attributes
    ----------
    vertices : tuple of (k_i, 3) float
        Vertices of each convex hull.
    faces : tuple of (m_i, 3) int
        Triangles of each hull (indices into its own vertices).
    method : str
        ``"coacd"`` or ``"convex_hull"`` (the fallback).
    attempts : int
        CoACD runs made (0 when read from the cache or when CoACD was not tried).
    seconds : float
        Wall time spent decomposing when it was computed (not the cache look-up).
    cached : bool
        True when read back from the on-disk cache.
    errors : tuple of str
        Why each failed CoACD attempt failed (empty on a clean run).
    key : str
        The cache key (hash of the mesh and the parameters).
    prepared : dict
        How the mesh was prepared for CoACD (``method`` ``"manifold3d"``, ``"voxel_remesh"`` or
        ``"cluster"``, ``faces_in``, ``faces``, ``watertight``, ``preprocess_mode``,
        ``voxel_size`` when remeshed, ``seconds``, ``coacd_seconds``); empty on the fallback.
    """

    vertices: tuple[np.ndarray, ...]
    faces: tuple[np.ndarray, ...]
    method: str
    attempts: int = 0
    seconds: float = 0.0
    cached: bool = False
    errors: tuple[str, ...] = ()
    key: str = ""
    prepared: dict[str, object] = field(default_factory=dict, compare=False, hash=False)

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise InputError(f"Decomposition.method must be one of {METHODS}, got {self.method!r}")
        if len(self.vertices) != len(self.faces) or not self.vertices:
            raise InputError(
                f"Decomposition needs >= 1 hull and as many face arrays as vertex arrays, got "
                f"{len(self.vertices)} and {len(self.faces)}"
            )
        for v, f in zip(self.vertices, self.faces, strict=True):
            if v.ndim != 2 or v.shape[1] != 3 or len(v) < 4 or not np.isfinite(v).all():
                raise InputError(f"each hull needs (k >= 4, 3) finite vertices, got {v.shape}")
            if f.ndim != 2 or f.shape[1] != 3:
                raise InputError(f"each hull needs (m, 3) faces, got {f.shape}")

    @property
    def n_hulls(self) -> int:
        return len(self.vertices)

    @property
    def fallback(self) -> bool:
        """True when the convex hull of the whole mesh stands in for a failed CoACD run."""
        return self.method != "coacd"

    def info(self) -> dict[str, object]:
        """JSON-ready summary (recorded in every TrialResult)."""
        return {
            "method": self.method,
            "n_hulls": self.n_hulls,
            "fallback": self.fallback,
            "attempts": self.attempts,
            "seconds": round(self.seconds, 4),
            "cached": self.cached,
            "errors": list(self.errors),
            "key": self.key,
            "prepared": dict(self.prepared),
        }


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


def cache_dir(config: TrialConfig | None = None) -> Path:
    """The decomposition cache folder: ``config.cache_dir``, else ``$HANDLEGRASP_CACHE/coacd``,
    else ``~/.cache/handlegrasp/coacd``."""
    if config is not None and config.cache_dir:
        return Path(config.cache_dir).expanduser()
    root = os.environ.get("HANDLEGRASP_CACHE")
    if root:
        return Path(root).expanduser() / "coacd"
    return Path.home() / ".cache" / "handlegrasp" / "coacd"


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
    key = _key(vertices, faces, params)
    folder = cache_dir(config)
    path = folder / f"{key}.npz"
    hit = _read_cache(path, key)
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
        _write_cache(path, dec)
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
    from envs._coacd_worker import _cluster

    v, f = _cluster(np.asarray(mesh.vertices, np.float64), np.asarray(mesh.faces), max_faces)
    out = trimesh.Trimesh(v, f, process=True)
    out.metadata.update(mesh.metadata)
    out.metadata["simplified"] = {
        "method": "vertex_clustering", "faces_in": int(len(mesh.faces)), "faces": len(out.faces),
    }
    return out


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


def _key(vertices: np.ndarray, faces: np.ndarray, params: dict[str, object]) -> str:
    h = hashlib.sha256()
    h.update(f"v{CACHE_VERSION}".encode())
    h.update(json.dumps(tool_versions(), sort_keys=True).encode())
    h.update(np.ascontiguousarray(np.round(vertices, 9)).tobytes())
    h.update(np.ascontiguousarray(faces).tobytes())
    h.update(json.dumps(params, sort_keys=True).encode())
    return h.hexdigest()[:32]


def _run_child(
    mesh: trimesh.Trimesh, params: dict[str, object], seed: int, timeout: float
) -> tuple[list[tuple[np.ndarray, np.ndarray]], dict[str, object]]:
    prep = {"max_faces": params["simplify_faces"], "voxels": params["remesh_voxels"]}
    coacd_params = {k: v for k, v in params.items() if k not in ("simplify_faces", "remesh_voxels")}
    coacd_params.update(seed=int(seed), prepare=prep)
    with tempfile.TemporaryDirectory(prefix="handlegrasp-coacd-") as tmp:
        src, dst = Path(tmp) / "in.npz", Path(tmp) / "out.npz"
        np.savez(
            src,
            vertices=np.asarray(mesh.vertices, np.float64),
            faces=np.asarray(mesh.faces, np.int64),
            params=np.array(json.dumps(coacd_params)),
        )
        env = dict(os.environ)
        env.setdefault("OMP_NUM_THREADS", "1")
        # the worker runs by path (sys.path[0] is envs/); it imports handlegrasp.manifold, so
        # the checkout's root goes first, installed or not
        root = str(Path(__file__).resolve().parents[1])
        env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
        try:
            proc = subprocess.run(
                [sys.executable, str(_WORKER), str(src), str(dst)],
                capture_output=True, text=True, timeout=timeout, env=env, check=False,
            )
        except subprocess.TimeoutExpired as exc:
            raise DecompositionError(f"CoACD timed out after {timeout:.0f} s") from exc
        if proc.returncode != 0:
            tail = " | ".join(line for line in proc.stderr.strip().splitlines()[-3:])
            if proc.returncode < 0:
                how = f"killed by {signal.Signals(-proc.returncode).name}"
            else:
                how = f"exit status {proc.returncode}"
            raise DecompositionError(f"CoACD child process failed ({how}): {tail or 'no message'}")
        with np.load(dst) as out:
            return _split(out), json.loads(str(out["prepared"]))


def _split(data: np.lib.npyio.NpzFile) -> list[tuple[np.ndarray, np.ndarray]]:
    v_split = np.cumsum(data["vertex_counts"])[:-1]
    f_split = np.cumsum(data["face_counts"])[:-1]
    vs = np.split(np.asarray(data["vertices"], np.float64), v_split)
    fs = np.split(np.asarray(data["faces"], np.int64), f_split)
    return [(v, f) for v, f in zip(vs, fs, strict=True) if _solid(v)]


def _solid(v: np.ndarray) -> bool:
    """At least 4 vertices spanning 3-D (not flat), so MuJoCo can build the hull."""
    if len(v) < 4 or not np.isfinite(v).all():
        return False
    s = np.linalg.svd(v - v.mean(axis=0), compute_uv=False)
    return bool(s[0] > 0 and s[2] / s[0] > 1e-4)


def _read_cache(path: Path, key: str) -> Decomposition | None:
    if not path.is_file():
        return None
    try:
        with np.load(path) as data:
            meta = json.loads(str(data["meta"]))
            if meta["method"] != "coacd":
                return None  # a fallback is never served from the cache
            hulls = _split(data)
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


def _write_cache(path: Path, dec: Decomposition) -> None:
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
