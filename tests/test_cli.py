"""The handlegrasp command: facts on good meshes; exit 2 with one error line on bad input."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pytest
import trimesh

from handlegrasp.cli import EXIT_BROKEN_PIPE, main

REPO = Path(__file__).resolve().parents[1]
COMMAND = [sys.executable, "-m", "handlegrasp"]


def _run(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*COMMAND, *args], capture_output=True, text=True, timeout=120,
                          cwd=REPO, env=env)


def _one_error_line(proc: subprocess.CompletedProcess[str]) -> str:
    """The single ``error:`` line of a run that exited 2 (asserted), without the prefix."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    return lines[0].removeprefix("error: ")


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


def _replays(folder: Path, n: int, stem: str = "trial") -> list[Path]:
    """``n`` empty ``.rrd`` files under ``folder`` (``replay`` lists them without opening them)."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = [folder / f"{stem}_{i:05d}.rrd" for i in range(n)]
    for path in paths:
        path.touch()
    return paths


@pytest.mark.parametrize("k", ["2", "9", "-1"])
def test_replay_open_out_of_range_names_the_valid_range(tmp_path: Path, k: str) -> None:
    _replays(tmp_path, 2)
    proc = _run("replay", str(tmp_path), "--open", k)
    message = _one_error_line(proc)
    assert message == f"--open {k}: no such replay; valid is 0..1 (the 2 listed above)"
    assert len(proc.stdout.splitlines()) == 2  # the listing came first


def test_replay_open_in_range_without_a_display_prints_the_command(tmp_path: Path) -> None:
    paths = _replays(tmp_path, 2)
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = _run("replay", str(tmp_path), "--open", "1", env=env)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    last = proc.stdout.splitlines()[-1]
    assert last.startswith("no display here; to view, run: ") and last.endswith(str(paths[1]))


@pytest.mark.parametrize("command", ["info", "grasp"])
@pytest.mark.parametrize("order", ["mesh first", "bundled first"])
def test_mesh_and_bundled_are_mutually_exclusive(tmp_path: Path, command: str,
                                                 order: str) -> None:
    path = tmp_path / "box.stl"
    trimesh.creation.box().export(path)
    args = [str(path), "--bundled", "mug"] if order == "mesh first" else \
        ["--bundled", "mug", str(path)]
    assert "not allowed with argument" in _one_error_line(_run(command, *args))


@pytest.mark.parametrize("command", ["info", "grasp"])
def test_unknown_bundled_name_lists_the_valid_names(command: str) -> None:
    message = _one_error_line(_run(command, "--bundled", "teapot"))
    assert message.startswith("argument --bundled: invalid choice: 'teapot' (choose from 'mug')")


@pytest.mark.parametrize("command, sources", [("info", "MESH --bundled"),
                                              ("grasp", "MESH --bundled --depth")])
def test_neither_mesh_nor_bundled_says_one_is_required(command: str, sources: str) -> None:
    assert f"one of the arguments {sources} is required" in _one_error_line(_run(command))


def test_stl_with_inf_prints_only_the_error_line(tmp_path: Path) -> None:
    path = tmp_path / "inf.stl"
    raw = bytearray(trimesh.exchange.stl.export_stl(trimesh.creation.box()))
    raw[96:100] = np.float32(np.inf).tobytes()  # x of the first triangle's first corner
    path.write_bytes(bytes(raw))
    message = _one_error_line(_run("info", str(path)))  # no RuntimeWarning lines before it
    assert "non-finite (NaN/inf) vertex coordinates in 1 of 36 vertices" in message
    assert "corner 0 of triangle 0: (inf, " in message


def test_obj_with_nan_text_says_non_finite_and_which_vertex(tmp_path: Path) -> None:
    path = tmp_path / "nan.obj"
    path.write_text("v 0 0 0\nv nan 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    message = _one_error_line(_run("grasp", str(path)))
    assert message == (f"{path}: non-finite (NaN/inf) vertex coordinates in 1 of 4 vertices; "
                       "the first is vertex 1: (nan, 0, 0)")


def test_huge_file_of_zeros_is_refused_quickly_naming_the_limit_and_option(
        tmp_path: Path) -> None:
    path = tmp_path / "zeros.stl"
    size = 2 * 1024**3
    with path.open("wb") as fh:
        fh.truncate(size)  # sparse: 2 GiB of zeros without writing them
    start = time.perf_counter()
    message = _one_error_line(_run("info", str(path)))
    assert time.perf_counter() - start < 15  # was 18 s and 4.3 GB before the size check
    assert f"the file has {size:,} bytes, more than the limit of {1024**3:,} bytes" in message
    assert "--max-file-size" in message
    # Past the size limit, the binary STL header's count (0 triangles) still refuses it at once.
    message = _one_error_line(_run("info", str(path), "--max-file-size", str(size)))
    assert f"header says 0 triangles, which take 84 + 50 * 0 = 84 bytes, but the file has " \
           f"{size:,} bytes" in message


def test_binary_stl_whose_header_count_disagrees_with_its_size(tmp_path: Path) -> None:
    path = tmp_path / "box.stl"
    raw = bytearray(trimesh.exchange.stl.export_stl(trimesh.creation.box()))  # 12 triangles
    raw[80:84] = (1_000_000).to_bytes(4, "little")
    path.write_bytes(bytes(raw))
    message = _one_error_line(_run("info", str(path)))
    assert "header says 1,000,000 triangles, which take 84 + 50 * 1,000,000 = 50,000,084 bytes, " \
           "but the file has 684 bytes" in message


@pytest.mark.parametrize("command", ["info", "grasp"])
def test_header_face_count_over_max_faces_names_the_option(tmp_path: Path, command: str) -> None:
    path = tmp_path / "box.stl"
    trimesh.creation.box().export(path)
    message = _one_error_line(_run(command, str(path), "--max-faces", "5"))
    assert "header says 12 faces, more than the limit of 5" in message and "--max-faces" in message


def test_grasp_refuses_a_file_over_max_file_size(tmp_path: Path) -> None:
    path = tmp_path / "box.stl"
    trimesh.creation.box().export(path)
    message = _one_error_line(_run("grasp", str(path), "--max-file-size", "100"))
    assert "--max-file-size" in message and "100" in message


def test_replay_of_a_file_refuses_open(tmp_path: Path) -> None:
    path = _replays(tmp_path, 1)[0]
    message = _one_error_line(_run("replay", str(path), "--open", "0"))
    assert message.startswith("--open K picks a replay of a results folder;")


def test_closed_stdout_before_any_output_exits_quietly(tmp_path: Path) -> None:
    proc = subprocess.Popen([*COMMAND, "info", "--bundled", "mug"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, cwd=REPO)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # long before the command has loaded the mesh and printed anything
    err = proc.stderr.read()
    proc.stderr.close()
    assert proc.wait(timeout=120) == EXIT_BROKEN_PIPE == 141
    assert err == b""


def test_reader_that_stops_after_one_line_gets_a_quiet_exit(tmp_path: Path) -> None:
    # The listing (~400 kB) is far more than a pipe holds (64 kB), so the command is still
    # writing when the reader closes its end.
    paths = _replays(tmp_path, 4000, stem="a_fairly_long_replay_name_to_fill_the_pipe")
    assert sum(len(str(p)) + 1 for p in paths) > 4 * 65_536
    proc = subprocess.Popen([*COMMAND, "replay", str(tmp_path)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, cwd=REPO)
    assert proc.stdout is not None and proc.stderr is not None
    first = proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read()
    proc.stderr.close()
    assert first.decode().rstrip("\n") == str(paths[0])
    assert proc.wait(timeout=120) == EXIT_BROKEN_PIPE
    assert err == b""


NUMERIC = [
    (("grasp", "--bundled", "mug", "--seed", "-1"), "argument --seed: "),
    (("grasp", "--bundled", "mug", "--seed", "x"), "argument --seed: "),
    (("grasp", "--bundled", "mug", "--fingers", "3"), "argument --fingers: "),
    (("grasp", "--bundled", "mug", "--mu", "0"), "argument --mu: "),
    (("grasp", "--bundled", "mug", "--mu", "nan"), "argument --mu: "),
    (("grasp", "--bundled", "mug", "--gravity", "0", "0", "inf"), "argument --gravity: "),
    (("train", "--seed", "-1"), "argument --seed: "),
    (("info", "--bundled", "mug", "--max-faces", "0"), "argument --max-faces: "),
    (("info", "--bundled", "mug", "--max-file-size", "-5"), "argument --max-file-size: "),
    (("replay", ".", "--open", "one"), "argument --open: "),
    (("grasp", "--bundled", "mug", "--fingertip-radius", "0"), "argument --fingertip-radius: "),
    (("grasp", "--bundled", "mug", "--max-faces", "0"), "argument --max-faces: "),
    (("bench", "--trials", "-1"), "argument --trials: "),
    (("bench", "--limit", "0"), "argument --limit: "),
    (("bench", "--seed", "-3"), "argument --seed: "),
    (("bench", "--workers", "0"), "argument --workers: "),
    (("bench", "--fingers", "3"), "argument --fingers: "),
    (("bench", "--mu", "-0.5"), "argument --mu: "),
    (("bench", "--sets", "0"), "argument --sets: "),
    (("bench", "--timeout", "0"), "argument --timeout: "),
    (("bench", "--perturbation", "-0.1"), "argument --perturbation: "),
    (("bench", "--gallery", "-1"), "argument --gallery: "),
]


@pytest.mark.parametrize(("args", "prefix"), NUMERIC, ids=[" ".join(a) for a, _ in NUMERIC])
def test_numeric_option_errors_name_the_option(args: tuple[str, ...], prefix: str) -> None:
    assert _one_error_line(_run(*args)).startswith(prefix)


def test_version_prints_the_package_version() -> None:
    proc = _run("--version")
    assert proc.returncode == 0 and proc.stderr == ""
    assert proc.stdout == f"handlegrasp {version('handlegrasp')}\n"
