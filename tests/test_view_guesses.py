"""The guessed contacts' errors against the true mesh (``benchmarks.view_guesses``), on a box
whose answers are known."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh

from benchmarks.view_guesses import contact_errors, guess_tables, main

HALF = 0.05  # the box's half-size, m
ATOL = 1e-9  # exact queries on a box


def _box() -> trimesh.Trimesh:
    return trimesh.creation.box([2 * HALF] * 3)


def test_errors_of_contacts_on_in_front_of_and_inside_a_face() -> None:
    tilt = np.radians(30.0)
    contacts = np.array([[HALF, 0, 0], [HALF + 0.01, 0, 0], [HALF - 0.01, 0, 0], [HALF, 0, 0]])
    normals = np.array([[1.0, 0, 0], [1, 0, 0], [1, 0, 0], [np.cos(tilt), np.sin(tilt), 0]])
    dist, angle = contact_errors(_box(), contacts, normals)
    np.testing.assert_allclose(dist, [0.0, 0.01, -0.01, 0.0], atol=ATOL)
    np.testing.assert_allclose(angle, [0.0, 0.0, 0.0, 30.0], atol=1e-6)


def _record(contacts: list, normals: list, observed: list, success: bool) -> dict:
    return {"corpus": "synthetic", "object": "box", "planner": "handle@single",
            "contacts": contacts, "normals": normals, "success": success,
            "plan_info": {"observed": observed}, "view": {"view": "single"}}


def test_tables_count_the_guesses_and_where_they_lie() -> None:
    face = [[HALF, 0, 0], [-HALF, 0, 0], [0, HALF, 0], [0, -HALF, 0]]
    guess_out = [[-HALF - 0.01, 0, 0], [-HALF - 0.02, 0, 0]]  # 10 and 20 mm in front
    rows = [
        _record(face[:2] + face[2:], [[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]],
                [True, True, True, True], True),
        _record([face[0], guess_out[0], face[2], guess_out[1]],
                [[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [-1, 0, 0]],
                [True, False, True, False], False),
    ]
    text = guess_tables(rows, {("synthetic", "box"): _box()}, mu=0.5)
    assert "| handle@single | synthetic | 2 | 15.0 | +15.0 | 100% | 0.0 deg | 100% | 0.0 deg |" \
        in text
    assert "| handle@single | 0 | 1 | 100.0% |" in text
    assert "| handle@single | 2 | 1 | 0.0% |" in text


def test_a_folder_without_a_run_is_one_error_line(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and "trials.jsonl" in err[0]


def test_a_run_without_single_views_is_one_error_line(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    row = _record([[HALF, 0, 0]] * 4, [[1.0, 0, 0]] * 4, [True] * 4, True)
    row["view"] = None  # a full-mesh trial
    (tmp_path / "trials.jsonl").write_text(json.dumps(row) + "\n")
    assert main([str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--view single" in err[0]
