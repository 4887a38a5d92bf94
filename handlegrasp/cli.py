"""The ``handlegrasp`` command.

Every subcommand has ``--help``; ``handlegrasp --version`` prints the version. Bad input exits
with status 2 and one line ``error: <reason>`` on stderr, no traceback (``--debug`` shows it);
a bad numeric option's line names the option. When the reader of stdout goes away (``handlegrasp
info X | head -1``) the command stops quietly with status 141 (128 + SIGPIPE, what a shell
reports for a tool ended by the signal), printing nothing more. Heavy modules are imported by
the subcommand that needs them, never at start-up.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable, Sequence

import numpy as np

from handlegrasp.errors import HandleGraspError
from handlegrasp.methods import DEFAULT_METHOD, HANDLE_METHODS

__all__ = ["main", "build_parser", "int_at_least", "float_bounded", "finite_float",
           "positive_float", "non_negative_float"]

Handler = Callable[[argparse.Namespace], int]

# Exit status when stdout's reader has gone: 128 + SIGPIPE, as for tools the signal ends.
EXIT_BROKEN_PIPE = 141


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one ``error:`` line with exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"error: {message} (see '{self.prog} --help')\n")
        raise SystemExit(2)


def _version() -> str:
    """The installed distribution's version, else ``handlegrasp.__version__``."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("handlegrasp")
    except PackageNotFoundError:
        from handlegrasp import __version__

        return __version__


class _VersionAction(argparse.Action):
    """``--version``: print ``handlegrasp <version>`` and exit 0 (looked up only when asked)."""

    def __init__(self, option_strings: Sequence[str], dest: str, help: str | None = None) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, help=help)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:
        print(f"handlegrasp {_version()}")
        parser.exit(0)


def int_at_least(low: int) -> Callable[[str], int]:
    """An argparse ``type=`` for integers >= ``low``; argparse names the option in the error."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected an integer >= {low}, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"expected an integer >= {low}, got {value}")
        return value

    return parse


def float_bounded(low: float | None = None, *, strict: bool = False) -> Callable[[str], float]:
    """An argparse ``type=`` for finite numbers, ``>= low`` (``> low`` when ``strict``) where
    ``low`` is given; argparse names the option in the error."""
    bound = "" if low is None else f" {'>' if strict else '>='} {low:g}"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not math.isfinite(value) or (
                low is not None and (value <= low if strict else value < low)):
            raise argparse.ArgumentTypeError(f"expected a finite number{bound}, got {text!r}")
        return value

    return parse


finite_float = float_bounded()
non_negative_float = float_bounded(0.0)
positive_float = float_bounded(0.0, strict=True)


def _add_mesh_source(parser: argparse.ArgumentParser, views: bool = False) -> None:
    """MESH or ``--bundled NAME`` (or, with ``views``, ``--depth VIEW.npz``): exactly one."""
    from handlegrasp.assets import BUNDLED

    names = sorted(BUNDLED)
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("mesh", nargs="?", metavar="MESH",
                        help="OFF, OBJ, STL, PLY, GLB or GLTF file" + (
                            "; or a point cloud seen from one camera: a PLY without faces, "
                            ".xyz or .npy ((N, 3) points or (N, 6) points and normals)"
                            if views else ""))
    source.add_argument("--bundled", metavar="NAME", choices=names,
                        help=f"use a mesh shipped with the package ({', '.join(names)}) "
                             "instead of MESH")
    if views:
        source.add_argument("--depth", metavar="VIEW.npz",
                            help="plan from one depth image: an .npz with depth (H, W) metres "
                                 "along the optical axis, K (3, 3) intrinsics and "
                                 "camera_to_world (4, 4), OpenCV camera axes")


def _mesh_arg(args: argparse.Namespace) -> str:
    if getattr(args, "depth", None):
        if not str(args.depth).lower().endswith(".npz"):
            raise HandleGraspError(f"--depth {args.depth}: a depth view is an .npz file")
        return str(args.depth)
    if getattr(args, "bundled", None):
        from handlegrasp.assets import bundled_path

        return str(bundled_path(args.bundled))
    if not getattr(args, "mesh", None):
        raise HandleGraspError("give a MESH path (or --bundled NAME)")
    return str(args.mesh)


def _add_load_limits(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--max-faces", type=int_at_least(1), metavar="N",
                        help="refuse meshes with more faces (default: load_mesh's, 2,000,000)")
    parser.add_argument("--max-file-size", type=int_at_least(1), metavar="BYTES",
                        help="refuse larger files before reading them (default: load_mesh's, "
                             "1 GiB)")


def _load_limits(args: argparse.Namespace) -> dict[str, int]:
    """``load_mesh`` keyword arguments for the limits given on the command line."""
    limits = {"max_faces": args.max_faces, "max_bytes": args.max_file_size}
    return {k: v for k, v in limits.items() if v is not None}


def _cmd_info(args: argparse.Namespace) -> int:
    from handlegrasp.frame import ObjectFrame
    from handlegrasp.mesh import load_mesh

    mesh = load_mesh(_mesh_arg(args), **_load_limits(args))
    frame = ObjectFrame.from_mesh(mesh)
    facts = {
        "path": mesh.metadata.get("source"),
        "vertices": int(len(mesh.vertices)),
        "faces": int(len(mesh.faces)),
        "watertight": bool(mesh.is_watertight),
        "components": int(mesh.body_count),
        "extents": np.asarray(mesh.extents).round(9).tolist(),
        "area": float(mesh.area),
        "volume": float(mesh.volume) if mesh.is_watertight else None,
        "repairs": list(mesh.metadata.get("repairs", [])),
        "frame": frame.to_dict(),
    }
    if args.json:
        print(json.dumps(facts, indent=2))
        return 0
    print(f"mesh        {facts['path']}")
    print(f"vertices    {facts['vertices']:,}")
    print(f"faces       {facts['faces']:,}")
    print(f"watertight  {'yes' if facts['watertight'] else 'no'}")
    print(f"components  {facts['components']}")
    print("extents     " + " x ".join(f"{e:.4g}" for e in facts["extents"]))
    print(f"area        {facts['area']:.6g}")
    if facts["volume"] is not None:
        print(f"volume      {facts['volume']:.6g}")
    print(f"repairs     {'; '.join(facts['repairs']) or 'none'}")
    print(f"frame       origin {np.round(frame.origin, 6).tolist()} ({frame.method} moments)")
    for i, axis in enumerate(frame.rotation.T):
        print(f"  axis {i}    {np.round(axis, 6).tolist()}  variance {frame.eigenvalues[i]:.6g}")
    return 0


def _cmd_grasp(args: argparse.Namespace) -> int:
    from handlegrasp.pipeline import plan_grasp
    from handlegrasp.plan import STRATEGIES

    gravity = None if args.gravity is None else [float(v) for v in args.gravity]
    opts: dict[str, object] = {"load": _load_limits(args)}
    if args.fingertip_radius is not None:
        opts["fingertip_radius"] = float(args.fingertip_radius)
    opts["handle_method"] = args.handle_method
    plan = plan_grasp(_mesh_arg(args), fingers=args.fingers, mu=args.mu, seed=args.seed,
                      gravity=gravity, **opts)
    if args.rrd:
        from handlegrasp.view_surface import single_view_input
        from handlegrasp.viz import log_plan

        view = single_view_input(_mesh_arg(args))  # a view is shown as its reconstructed surface
        log_plan(_mesh_arg(args) if view is None else view.world_mesh(), plan, args.rrd)
    if args.json:
        text = json.dumps(plan.to_dict(), indent=2)
        if args.json == "-":
            print(text)
        else:
            with open(args.json, "w") as fh:
                fh.write(text + "\n")
    if args.json != "-":
        part = plan.parts[plan.handle]
        if plan.handle_found:
            print(f"handle      part {plan.handle} of {len(plan.parts)} ({len(part.faces)} faces, "
                  f"score {part.score:.3f})")
        else:
            print(f"handle      no handle found: {plan.no_handle_reason}")
            print(f"body        part {plan.handle} of {len(plan.parts)} ({len(part.faces)} faces)")
        if plan.grasp_part != plan.handle:
            print(f"grasped     part {plan.grasp_part} (no grasp closed on the handle)")
        fc = plan.force_closure
        print(f"grasp       {plan.fingers} fingers, mu {plan.mu}: sufficient {fc['sufficient']}, "
              f"hull {fc['hull']}, epsilon {fc['epsilon']:.4f}")
        if plan.strategy is not None:
            print(f"strategy    {plan.strategy}: {STRATEGIES[plan.strategy]}")
        print(f"fingertip   radius {plan.fingertip_radius:.4g} mesh units "
              f"({plan.fingertip_radius_source})")
        for c, n, seen in zip(plan.contacts, plan.normals, plan.observed, strict=True):
            print(f"  contact   {np.round(c, 5).tolist()}  normal {np.round(n, 3).tolist()}"
                  + ("" if seen else "  (not observed)"))
        print("timings     " + ", ".join(f"{k} {v * 1000:.0f} ms" for k, v in plan.timings.items()))
        if args.rrd:
            print(f"recording   {args.rrd}")
        for note in plan.notes:
            print(f"note        {note}")
    return 0


def _cmd_train(args: argparse.Namespace) -> int:
    from handlegrasp.handle import train

    result = train(out=args.out, seed=args.seed)
    print(result if isinstance(result, str) else json.dumps(result, indent=2, default=str))
    return 0


def _cmd_replay(args: argparse.Namespace) -> int:
    from pathlib import Path

    target = Path(args.target)
    if not target.exists():
        raise HandleGraspError(f"{target}: no such file or directory")
    if args.open is not None and not target.is_dir():
        raise HandleGraspError(f"--open K picks a replay of a results folder; {target} is a "
                               f"file: give the folder, or the .rrd file without --open")
    if target.is_dir():
        from benchmarks.report import list_replays

        replays = list_replays(target)
        if not replays:
            raise HandleGraspError(f"{target}: holds no .rrd replay")
        for path in replays:
            print(path)
        if args.open is None:
            return 0
        if not 0 <= args.open < len(replays):
            raise HandleGraspError(
                f"--open {args.open}: no such replay; valid is 0..{len(replays) - 1} "
                f"(the {len(replays)} listed above)")
        target = replays[args.open]
    from envs import open_replay

    print(open_replay(target))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="handlegrasp", description="Grasp objects by their handles.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    parser.add_argument("--version", action=_VersionAction, help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    info = sub.add_parser("info", help="print a mesh's facts and object frame")
    _add_mesh_source(info)
    info.add_argument("--json", action="store_true", help="print JSON instead of text")
    _add_load_limits(info)
    info.set_defaults(handler=_cmd_info)

    grasp = sub.add_parser("grasp", help="plan a force-closure grasp on the object's handle")
    _add_mesh_source(grasp, views=True)
    grasp.add_argument("--fingers", type=int_at_least(4), default=4,
                       help="number of contacts, >= 4 (default 4)")
    grasp.add_argument("--mu", type=positive_float, default=0.5,
                       help="friction coefficient (default 0.5)")
    grasp.add_argument("--seed", type=int_at_least(0), default=0, help="random seed (default 0)")
    grasp.add_argument("--gravity", type=finite_float, nargs=3, metavar=("GX", "GY", "GZ"),
                       help="gravity direction in the mesh's coordinates")
    grasp.add_argument("--fingertip-radius", type=positive_float, metavar="R",
                       help="fingertip radius in the mesh's units, > 0 (default: the harness's "
                            "rule, 8%% of the largest extent clipped to 4-12 mm, the mesh taken "
                            "to be in metres)")
    grasp.add_argument("--handle-method", choices=list(HANDLE_METHODS), default=DEFAULT_METHOD,
                       help="which rules choose the handle (default %(default)s; 'paper': the "
                            "paper's network alone)")
    grasp.add_argument("--json", metavar="OUT", help="write the plan as JSON to OUT ('-' = stdout)")
    grasp.add_argument("--rrd", metavar="FILE", help="write a rerun recording of the plan")
    _add_load_limits(grasp)
    grasp.set_defaults(handler=_cmd_grasp)

    train = sub.add_parser("train",
                           help="train the handle network (reproduces the shipped weights)")
    train.add_argument("--out", metavar="WEIGHTS",
                       help="where to write the weights (default handlenet.npz here; seed 0 "
                            "reproduces the shipped handlegrasp/handle/weights.npz)")
    train.add_argument("--seed", type=int_at_least(0), default=0, help="network seed (default 0)")
    train.set_defaults(handler=_cmd_train)

    replay = sub.add_parser("replay", help="open a trial's rerun recording, or list a run's")
    replay.add_argument("target", metavar="RESULTS_DIR_OR_RRD",
                        help="an .rrd file or a bench --out folder")
    replay.add_argument("--open", type=int, metavar="K", help="with a folder: open its K-th replay")
    replay.set_defaults(handler=_cmd_replay)

    for register in _extra_commands():
        register(sub)
    return parser


def _extra_commands() -> list[Callable[[argparse._SubParsersAction], None]]:
    """Subcommands defined outside the library (the benchmark), when installed beside it."""
    try:
        from benchmarks.cli import register
    except ModuleNotFoundError:
        return []
    return [register]


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; the exit status (0, 2 on bad input, 141 when stdout's reader went)."""
    try:
        try:
            return _main(argv)
        finally:
            sys.stdout.flush()  # a closed pipe is found here, not at interpreter exit
    except BrokenPipeError:
        _stdout_to_devnull()
        return EXIT_BROKEN_PIPE


def _stdout_to_devnull() -> None:
    """Point stdout at /dev/null so the interpreter's final flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # stdout without a file descriptor (e.g. captured in tests)
        pass


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "handler", None):
        parser.print_help()
        return 2
    try:
        return int(args.handler(args))
    except BrokenPipeError:
        raise  # not an error: main() stops quietly
    except (HandleGraspError, ValueError, OSError) as exc:
        if args.debug:
            raise
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        sys.stderr.write(f"error: {message}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("error: interrupted\n")
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
