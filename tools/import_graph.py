"""Print which package of the project imports which, from the source (no module is imported).

    python tools/import_graph.py            # handlegrasp / envs / benchmarks, and third parties
    python tools/import_graph.py --units    # the same between subpackages and modules

An import inside a function (a lazy import, run only when that function is called) is marked
``lazy``; one at module level (``if TYPE_CHECKING:`` blocks included) is not. docs/ARCHITECTURE.md
("Import graph") quotes this script's output; tests/test_import_boundary.py enforces the rules.
"""

from __future__ import annotations

import argparse
import ast
from collections import defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("handlegrasp", "envs", "benchmarks")
#: the heavy or optional third-party packages whose importers are worth knowing
THIRD_PARTY = ("torch", "mujoco", "dm_control", "dm_env", "coacd", "rerun", "ray", "matplotlib")


def module_name(path: Path) -> str:
    """``handlegrasp/handle/choose.py`` -> ``handlegrasp.handle.choose`` (packages without
    ``.__init__``)."""
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path) -> list[tuple[str, bool]]:
    """``(absolute module name, lazy)`` of every import statement in a file."""
    tree = ast.parse(path.read_text())
    module = module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    eager: set[int] = set()
    for node in tree.body:
        if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            eager.update(id(n) for n in ast.walk(node))
        elif isinstance(node, ast.ClassDef):  # a class body runs at import; its methods do not
            for item in node.body:
                if not isinstance(item, ast.FunctionDef | ast.AsyncFunctionDef):
                    eager.update(id(n) for n in ast.walk(item))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                names = [".".join(base + ([node.module] if node.module else []))]
            else:
                names = [node.module or ""]
        else:
            continue
        out.extend((name, id(node) not in eager) for name in names)
    return out


def unit(module: str, depth: int) -> str:
    return ".".join(module.split(".")[:depth])


def graph(depth: int) -> dict[tuple[str, str], dict[str, bool]]:
    """``(importer unit, imported unit) -> {importing module: lazy only}``."""
    edges: dict[tuple[str, str], dict[str, bool]] = defaultdict(dict)
    for pkg in PACKAGES:
        for path in sorted((REPO / pkg).rglob("*.py")):
            module = module_name(path)
            for name, lazy in imports(path):
                top = name.split(".")[0]
                if top in PACKAGES:
                    a, b = unit(module, depth), unit(name, depth)
                elif top in THIRD_PARTY:
                    a, b = unit(module, depth), top
                else:
                    continue
                if a != b:
                    edges[(a, b)][module] = edges[(a, b)].get(module, True) and lazy
    return edges


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--units", action="store_true",
                        help="subpackages and modules (depth 2) instead of top-level packages")
    args = parser.parse_args()
    for (a, b), modules in sorted(graph(2 if args.units else 1).items()):
        lazy = all(modules.values())
        where = ", ".join(sorted(m for m in modules))
        print(f"{a} -> {b}{'  (lazy)' if lazy else ''}  [{where}]")


if __name__ == "__main__":
    main()
