"""Child process for CoACD: ``python -m handlegrasp.segmentation._coacd_child IN OUT SEED``.

Reads vertices, faces and options from the ``IN`` .npz, writes the hulls to the ``OUT`` .npz
(``v0, f0, v1, f1, ...``). Run in its own process because CoACD can abort on an assertion.
"""

from __future__ import annotations

import sys

import numpy as np


def main(argv: list[str]) -> int:
    """Run CoACD on the mesh in ``argv[0]`` and save its hulls to ``argv[1]``."""
    import coacd

    data = np.load(argv[0])
    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(data["vertices"], data["faces"]),
        threshold=float(data["threshold"]),
        max_convex_hull=int(data["max_hulls"]),
        mcts_iterations=int(data["mcts_iterations"]),
        resolution=int(data["resolution"]),
        seed=int(argv[2]),
    )
    out = {}
    for i, (v, f) in enumerate(parts):
        out[f"v{i}"] = np.asarray(v, dtype=np.float64)
        out[f"f{i}"] = np.asarray(f, dtype=np.int64)
    np.savez(argv[1], **out)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main(sys.argv[1:]))
