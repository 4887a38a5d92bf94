"""The ``handlegrasp`` command.

Every subcommand has ``--help``. Bad input exits with status 2 and one line ``error: <reason>``
on stderr, no traceback (``--debug`` shows it). Heavy modules are imported by the subcommand
that needs them, never at start-up.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence

import numpy as np

from handlegrasp.errors import HandleGraspError

__all__ = ["main", "build_parser"]

Handler = Callable[[argparse.Namespace], int]


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one ``error:`` line with exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"error: {message} (see '{self.prog} --help')\n")
        raise SystemExit(2)


def _mesh_arg(args: argparse.Namespace) -> str:
    if getattr(args, "bundled", None):
        from handlegrasp.assets import bundled_path

        return str(bundled_path(args.bundled))
    if not getattr(args, "mesh", None):
        raise HandleGraspError("give a MESH path (or --bundled NAME)")
    return str(args.mesh)


def _cmd_info(args: argparse.Namespace) -> int:
    from handlegrasp.frame import ObjectFrame
    from handlegrasp.mesh import load_mesh

    mesh = load_mesh(_mesh_arg(args), max_faces=args.max_faces)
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


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="handlegrasp", description="Grasp objects by their handles.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    info = sub.add_parser("info", help="print a mesh's facts and object frame")
    info.add_argument("mesh", nargs="?", metavar="MESH", help="OFF, OBJ, STL, PLY, GLB or GLTF file")
    info.add_argument("--bundled", metavar="NAME", help="use a mesh shipped with the package (mug)")
    info.add_argument("--json", action="store_true", help="print JSON instead of text")
    info.add_argument("--max-faces", type=int, default=2_000_000, help="refuse larger meshes")
    info.set_defaults(handler=_cmd_info)

    for register in _EXTRA_COMMANDS:
        register(sub)
    return parser


# Subcommands defined in other modules register here (each takes the subparsers object).
_EXTRA_COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = []


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "handler", None):
        parser.print_help()
        return 2
    try:
        return int(args.handler(args))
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
