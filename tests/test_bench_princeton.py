"""The Princeton objects in the main bench: the labelled psb-seg cups score their handle
contacts from handles.json, an optional corpus whose data is absent is skipped with a line
saying so while the rest runs, and a corpus's own limit."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from benchmarks.placement import handle_contact_rate
from benchmarks.runner import BenchConfig, run_bench
from handlegrasp.cli import main

CUP_AREA_TOL = 0.02  # handle area share on the simplified mesh vs handles.json's fraction
FLAT_COS = 0.95  # a face is flat to the table when its normal is within ~18 degrees of vertical
LABELLED_CUPS = 13  # cups of handles.json (21-24, 26-29, 31-34, 38)


def test_labelled_cups_come_first_and_carry_their_handles(psb_seg: Path) -> None:
    from benchmarks.corpora import PSBSegCorpus

    labels = json.loads((psb_seg / "handles.json").read_text())
    assert len(labels) == LABELLED_CUPS
    objects = PSBSegCorpus(psb_seg).objects(limit=6)  # 2 cups, 2 pliers, 2 vases
    cups = [o for o in objects if o.category == "cup"]
    assert [o.name for o in cups] == ["off/21", "off/22"] and all(o.labelled for o in cups)
    assert not any(o.labelled for o in objects if o.category != "cup")
    for cup in cups:
        mesh = cup.mesh()
        on = cup.handle_faces()
        share = mesh.area_faces[on].sum() / mesh.area
        assert share == pytest.approx(labels[cup.name[4:]]["handle_area_fraction"],
                                      abs=CUP_AREA_TOL)
        # contacts at handle faces score 1, at body faces 0
        body = np.setdiff1d(np.arange(len(mesh.faces)), on)
        assert handle_contact_rate(cup, mesh, mesh.triangles_center[on[:4]]) == 1.0
        assert handle_contact_rate(cup, mesh, mesh.triangles_center[body[:4]]) == 0.0


def test_princeton_objects_stand_on_the_table(psb_seg: Path) -> None:
    # stored +y up, they are turned to the bench's +z: a cup's outer bottom faces down (it has
    # more area than the thin rim and the inner bottom facing up), a plier lies flat, a vase's
    # height is vertical; the labelled handle faces are the same faces after the turn
    from benchmarks.corpora import PSBSegCorpus

    objects = {o.name: o for o in PSBSegCorpus(psb_seg).objects(limit=6)}
    for name in ("off/21", "off/22"):
        mesh = objects[name].mesh()
        normals, area = mesh.face_normals, mesh.area_faces
        down, up = area[normals[:, 2] < -FLAT_COS].sum(), area[normals[:, 2] > FLAT_COS].sum()
        assert down > 1.5 * up
    for name in ("off/201", "off/202"):  # pliers: the thin extent is the vertical one
        assert int(np.argmin(objects[name].mesh().extents)) == 2
    for name in ("off/361", "off/362"):  # vases: the tall extent is the vertical one
        assert int(np.argmax(objects[name].mesh().extents)) == 2


@pytest.mark.slow
def test_absent_princeton_data_is_skipped_and_the_rest_runs(tmp_path: Path,
                                                            monkeypatch: pytest.MonkeyPatch
                                                            ) -> None:
    empty = tmp_path / "no-psb"
    empty.mkdir()
    monkeypatch.setenv("HANDLEGRASP_PSB_SEG", str(empty))
    lines: list[str] = []
    config = BenchConfig(corpora=("synthetic",), optional_corpora=("psb-seg",), limit=3,
                         corpus_limits={"synthetic": 1}, planners=("random",), trials=1,
                         out=str(tmp_path / "run"), workers=1, gallery=0, replays=False)
    result = run_bench(config, progress=False, log=lines.append)
    skipped = [ln for ln in lines if "psb-seg skipped" in ln]
    assert len(skipped) == 1 and str(empty) in skipped[0]
    assert [o["corpus"] for o in result.objects] == ["synthetic"]  # its own limit: 1, not 3
    assert len(result.records) == 1
    assert "psb-seg" in result.summary["skipped_corpora"]
    report = (tmp_path / "run" / "report.md").read_text()
    assert "corpus psb-seg skipped" in report and "### Corpus synthetic" in report


def test_bad_corpus_limit_is_one_error_line(capsys: pytest.CaptureFixture,
                                            tmp_path: Path) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["bench", "--corpus-limit", "psb-seg=0", "--out", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: argument --corpus-limit: expected NAME=N")
