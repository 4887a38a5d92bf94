"""Run CoACD on one mesh, in a child process (``python _coacd_worker.py IN.npz OUT.npz``).

Run by file path, not as ``envs._coacd_worker``, so the child imports only numpy and coacd: CoACD
can abort the whole process with a C++ assertion, and the parent (envs.decompose) survives that,
reads the exit status, and retries or falls back.
"""

from __future__ import annotations

import json
import sys


def main(argv: list[str]) -> int:
    import coacd
    import numpy as np

    src, dst = argv[1], argv[2]
    with np.load(src) as data:
        vertices = np.ascontiguousarray(data["vertices"], dtype=np.float64)
        faces = np.ascontiguousarray(data["faces"], dtype=np.int32)
        params = json.loads(str(data["params"]))
    coacd.set_log_level("error")
    parts = coacd.run_coacd(coacd.Mesh(vertices, faces), **params)
    v = [np.asarray(p[0], dtype=np.float64).reshape(-1, 3) for p in parts]
    f = [np.asarray(p[1], dtype=np.int64).reshape(-1, 3) for p in parts]
    np.savez(
        dst,
        vertices=np.concatenate(v) if v else np.zeros((0, 3)),
        faces=np.concatenate(f) if f else np.zeros((0, 3), dtype=np.int64),
        vertex_counts=np.array([len(x) for x in v], dtype=np.int64),
        face_counts=np.array([len(x) for x in f], dtype=np.int64),
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
