"""Run CoACD once on a mesh, in a child process with a time limit.

CoACD can abort the whole process with a C++ assertion and its time grows steeply with the face
count, so :func:`run_child` runs it as ``python -m handlegrasp.decomposition._child`` and turns
a time-out or a crash into a :class:`ChildTimeout` or :class:`ChildFailed` (both
:class:`~handlegrasp.decomposition.result.DecompositionError`). Each caller keeps its own retry
policy: the CoACD segmenter retries a crash with the next seed, the harness
(``envs.decompose``) retries either with another seed and then falls back.
"""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from handlegrasp.decomposition.result import DecompositionError
from handlegrasp.errors import MissingExtraError

__all__ = ["ChildFailed", "ChildTimeout", "Hulls", "run_child", "split_hulls"]

Hulls = list[tuple[np.ndarray, np.ndarray]]  # (k_i, 3) float vertices, (m_i, 3) int faces
_ROOT = str(Path(__file__).resolve().parents[2])  # the folder holding this handlegrasp


class ChildTimeout(DecompositionError):
    """CoACD's child process ran out of time (``timeout`` seconds)."""

    def __init__(self, timeout: float) -> None:
        super().__init__(f"CoACD timed out after {timeout:.0f} s")
        self.timeout = timeout


class ChildFailed(DecompositionError):
    """CoACD's child process died or wrote nothing (``returncode``, ``stderr``)."""

    def __init__(self, returncode: int, stderr: str) -> None:
        tail = " | ".join(line for line in stderr.strip().splitlines()[-3:])
        if returncode < 0:
            how = f"killed by {signal.Signals(-returncode).name}"
        else:
            how = f"exit status {returncode}"
        super().__init__(f"CoACD child process failed ({how}): {tail or 'no message'}")
        self.returncode, self.stderr = returncode, stderr


def run_child(vertices: np.ndarray, faces: np.ndarray, params: dict[str, Any], *,
              timeout: float, single_thread: bool = False) -> tuple[Hulls, dict[str, Any]]:
    """CoACD's hulls of a mesh, computed in a child process.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    params : dict
        CoACD's keyword arguments (``threshold``, ``seed``, ...), JSON-ready; with
        ``"prepare": {"max_faces": int, "voxels": int}`` the child first prepares the mesh
        (:func:`handlegrasp.decomposition.prepare.prepare`).
    timeout : float
        Seconds allowed for the child (preparation included).
    single_thread : bool
        Run CoACD's OpenMP loops on one thread unless ``OMP_NUM_THREADS`` is already set.

    Returns
    -------
    hulls : list of ``(vertices (k, 3) float64, faces (j, 3) int64)``
        Every part CoACD returned, in its order (possibly none).
    prepared : dict
        The preparation's record (``{}`` without one), with ``coacd_seconds``.

    Raises
    ------
    ChildTimeout, ChildFailed
    MissingExtraError
        coacd is not installed.
    """
    if importlib.util.find_spec("coacd") is None:
        raise MissingExtraError("convex decomposition needs the coacd package: pip install coacd")
    with tempfile.TemporaryDirectory(prefix="handlegrasp-coacd-") as tmp:
        src, dst = Path(tmp) / "in.npz", Path(tmp) / "out.npz"
        np.savez(
            src,
            vertices=np.asarray(vertices, np.float64),
            faces=np.asarray(faces, np.int64),
            params=np.array(json.dumps(params)),
        )
        env = dict(os.environ)
        if single_thread:
            env.setdefault("OMP_NUM_THREADS", "1")
        # the child imports this handlegrasp, installed or a checkout
        env["PYTHONPATH"] = os.pathsep.join(p for p in (_ROOT, env.get("PYTHONPATH")) if p)
        try:
            proc = subprocess.run(
                [sys.executable, "-m", "handlegrasp.decomposition._child", str(src), str(dst)],
                capture_output=True, text=True, timeout=timeout, env=env, check=False,
            )
        except subprocess.TimeoutExpired:
            raise ChildTimeout(timeout) from None
        if proc.returncode != 0 or not dst.is_file():
            raise ChildFailed(proc.returncode, proc.stderr or "")
        with np.load(dst) as out:
            return split_hulls(out), json.loads(str(out["prepared"]))


def split_hulls(data: Any) -> Hulls:
    """The hulls of a child's (or a cache entry's) ``vertices``/``faces``/``*_counts`` arrays."""
    if len(data["vertex_counts"]) == 0:
        return []
    v_split = np.cumsum(data["vertex_counts"])[:-1]
    f_split = np.cumsum(data["face_counts"])[:-1]
    vs = np.split(np.asarray(data["vertices"], np.float64), v_split)
    fs = np.split(np.asarray(data["faces"], np.int64), f_split)
    return list(zip(vs, fs, strict=True))
