"""The cap rule: a small compact part is not the grip beside a long round part."""

from __future__ import annotations

import numpy as np
import trimesh

from handlegrasp.frame import normalised
from handlegrasp.handle.cap import cap_rule
from handlegrasp.handle.standout import part_shapes


def _shapes(*meshes: trimesh.Trimesh):
    whole = trimesh.util.concatenate(list(meshes))
    ends = np.cumsum([0] + [len(m.faces) for m in meshes])
    parts = [np.arange(a, b) for a, b in zip(ends[:-1], ends[1:], strict=True)]
    return part_shapes(normalised(whole)[2], parts)


def test_a_bottles_cap_loses_to_its_body() -> None:
    body = trimesh.creation.cylinder(radius=0.035, height=0.2, sections=48)
    cap = trimesh.creation.cylinder(radius=0.012, height=0.02, sections=32)
    cap.apply_translation([0.0, 0.0, 0.11])
    rule = cap_rule(_shapes(body, cap))
    assert rule[1, 0] and not rule[0, 1]


def test_a_knob_on_a_flat_lid_keeps_its_chance() -> None:
    plate = trimesh.creation.cylinder(radius=0.1, height=0.01, sections=64)  # flat: no grip
    knob = trimesh.creation.cylinder(radius=0.012, height=0.02, sections=32)
    knob.apply_translation([0.0, 0.0, 0.015])
    assert not cap_rule(_shapes(plate, knob)).any()


def test_a_mug_handle_is_no_cap() -> None:
    from handlegrasp.synth import make_object

    obj = make_object("mug", 0)
    parts = [obj.part_faces(i) for i in range(2)]
    rule = cap_rule(part_shapes(normalised(obj.mesh)[2], parts))
    assert not rule[obj.handle].any()
