"""Against the human segmentations of the Princeton Segmentation Benchmark (skips without it)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from handlegrasp.segmentation import rand_index_error, segment

# Mean area-weighted Rand Index error against the humans, per mesh. One segment scores about
# 0.49 on this subset and humans among themselves about 0.12; a working segmenter stays well
# below the first (the benchmark's own mean target, 0.15, is measured over all 60 meshes by
# benchmarks/segmentation.py, not here).
PSB_RI_MAX = 0.25
# Segments: humans mark about 2 to 6 parts on these meshes.
PSB_SEGMENTS = (2, 8)


@pytest.mark.parametrize("mesh_id", [22, 205, 365])  # a cup with a handle, a plier, a vase
def test_agrees_with_the_humans(psb_seg: Path, mesh_id: int) -> None:
    mesh = trimesh.load(psb_seg / "off" / f"{mesh_id}.off", process=False)
    humans = [
        np.loadtxt(p, dtype=np.int64)
        for p in sorted((psb_seg / "seg" / str(mesh_id)).glob("*.seg"))
    ]
    assert humans and all(len(h) == len(mesh.faces) for h in humans)
    labels = segment(mesh)
    assert labels.shape == (len(mesh.faces),)
    assert PSB_SEGMENTS[0] <= labels.max() + 1 <= PSB_SEGMENTS[1]
    error = np.mean([rand_index_error(labels, h, mesh.area_faces) for h in humans])
    assert error <= PSB_RI_MAX, f"mesh {mesh_id}: Rand Index error {error:.3f}"
