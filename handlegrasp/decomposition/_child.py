"""The decomposition's child process: ``python -m handlegrasp.decomposition._child IN OUT``.

Reads ``vertices``, ``faces`` and ``params`` (JSON: CoACD's keyword arguments, with an optional
``"prepare": {"max_faces", "voxels"}``) from the ``IN`` .npz; when ``prepare`` is given, the mesh
first goes through :func:`handlegrasp.decomposition.prepare.prepare` and CoACD runs with the
``preprocess_mode`` it chose. Writes the hulls to the ``OUT`` .npz as ``vertices``, ``faces``
(concatenated), ``vertex_counts``, ``face_counts`` and ``prepared`` (JSON; ``{}`` without a
preparation). It imports numpy, coacd and, for the preparation, manifold3d, trimesh and scipy,
never MuJoCo or torch: CoACD can abort the whole process with a C++ assertion, and the parent
(:mod:`handlegrasp.decomposition.runner`) survives that and reads the exit status.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np


def main(argv: list[str]) -> int:
    """Decompose the mesh in ``argv[0]`` and save its hulls to ``argv[1]``."""
    import coacd

    with np.load(argv[0]) as data:
        vertices = np.ascontiguousarray(data["vertices"], dtype=np.float64)
        faces = np.ascontiguousarray(data["faces"], dtype=np.int64)
        params = json.loads(str(data["params"]))
    prep = params.pop("prepare", None)
    info: dict[str, object] = {}
    if prep is not None:
        from handlegrasp.decomposition.prepare import prepare

        vertices, faces, info = prepare(vertices, faces, int(prep["max_faces"]),
                                        int(prep["voxels"]))
        params["preprocess_mode"] = info["preprocess_mode"]
    coacd.set_log_level("error")
    start = time.perf_counter()
    parts = coacd.run_coacd(
        coacd.Mesh(np.ascontiguousarray(vertices), np.ascontiguousarray(faces, dtype=np.int32)),
        **params,
    )
    if prep is not None:
        info["coacd_seconds"] = round(time.perf_counter() - start, 3)
    v = [np.asarray(p[0], dtype=np.float64).reshape(-1, 3) for p in parts]
    f = [np.asarray(p[1], dtype=np.int64).reshape(-1, 3) for p in parts]
    np.savez(
        argv[1],
        vertices=np.concatenate(v) if v else np.zeros((0, 3)),
        faces=np.concatenate(f) if f else np.zeros((0, 3), dtype=np.int64),
        vertex_counts=np.array([len(x) for x in v], dtype=np.int64),
        face_counts=np.array([len(x) for x in f], dtype=np.int64),
        prepared=np.array(json.dumps(info)),
    )
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main(sys.argv[1:]))
