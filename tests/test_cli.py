"""The handlegrasp command: facts on good meshes; exit 2 with one error line on bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import trimesh

from handlegrasp.cli import main


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "handlegrasp", *args], capture_output=True,
                          text=True, timeout=120)


def test_info_prints_facts(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "box.stl"
    trimesh.creation.box((1, 2, 3)).export(path)
    assert main(["info", str(path), "--json"]) == 0
    facts = json.loads(capsys.readouterr().out)
    assert facts["faces"] == 12 and facts["watertight"] is True and facts["components"] == 1
    assert sorted(facts["extents"]) == pytest.approx([1, 2, 3])
    assert facts["frame"]["method"] == "volume"


def test_info_on_the_bundled_mug(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", "--bundled", "mug"]) == 0
    out = capsys.readouterr().out
    assert "watertight  yes" in out and "faces       1,056" in out


BAD = {
    "missing": ["info", "/definitely/not/here.off"],
    "directory": ["info", "{tmp}"],
    "format": ["info", "{tmp}/x.txt"],
    "empty": ["info", "{tmp}/empty.off"],
    "points": ["info", "{tmp}/points.off"],
    "nan": ["info", "{tmp}/nan.off"],
    "unknown bundled": ["info", "--bundled", "teapot"],
    "no command": ["frobnicate"],
    "bad option": ["info", "--max-faces", "many"],
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_exits_2_with_one_error_line(tmp_path: Path, case: str) -> None:
    (tmp_path / "x.txt").write_text("hello")
    (tmp_path / "empty.off").write_text("")
    (tmp_path / "points.off").write_text("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n")
    (tmp_path / "nan.off").write_text("OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n")
    args = [a.replace("{tmp}", str(tmp_path)) for a in BAD[case]]
    proc = _run(*args)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    assert "Traceback" not in proc.stderr


def test_debug_shows_the_traceback() -> None:
    proc = _run("--debug", "info", "/definitely/not/here.off")
    assert proc.returncode != 0 and "Traceback" in proc.stderr


@pytest.mark.parametrize("command", ["info"])
def test_every_subcommand_has_help(command: str) -> None:
    proc = _run(command, "--help")
    assert proc.returncode == 0 and "usage:" in proc.stdout
