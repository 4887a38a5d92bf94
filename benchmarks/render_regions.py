"""Render each YCB grip region for checking by eye: face centroids, those in the region red.

Three views per object (top: x-y, front: x-z, side: y-z) in one PNG, on the mesh the bench
plans on (simplified as by ``benchmarks.corpora``).

    python -m benchmarks.render_regions [--out results/regions] [NAME ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from benchmarks.regions import Region, load_regions

VIEWS = (("top (x-y)", 0, 1), ("front (x-z)", 0, 2), ("side (y-z)", 1, 2))


def render(name: str, region: Region, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from benchmarks.handle_real import ycb_mesh

    mesh = ycb_mesh(name)
    c = mesh.triangles_center
    inside = region.contains(c)
    share = float(mesh.area_faces[inside].sum() / mesh.area_faces.sum())
    fig, axes = plt.subplots(1, 3, figsize=(15, 5))
    for ax, (title, i, j) in zip(axes, VIEWS, strict=True):
        ax.scatter(c[~inside, i], c[~inside, j], s=1, c="0.6")
        ax.scatter(c[inside, i], c[inside, j], s=1, c="red")
        ax.set_aspect("equal")
        ax.set_title(title)
        ax.set_xlabel("xyz"[i])
        ax.set_ylabel("xyz"[j])
    fig.suptitle(f"{name}: {region.grip} ({region.describe()}), red {100 * share:.0f}% of area")
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}.png"
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="object stems (default: all)")
    parser.add_argument("--out", type=Path, default=Path("results/regions"))
    args = parser.parse_args(argv)
    regions = load_regions()
    for name in args.names or list(regions):
        print(render(name, regions[name], args.out), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
