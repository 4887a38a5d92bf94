"""Small meshes shipped with the package, found from the package (never the working directory)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from handlegrasp.errors import InputError, choices

__all__ = ["bundled_path", "BUNDLED"]

BUNDLED: dict[str, str] = {
    "mug": "mug.off",  # open cup with a half-torus handle, metres, 1,056 faces
}


def bundled_path(name: str) -> Path:
    """Path of a bundled mesh by name (``"mug"``)."""
    if name not in BUNDLED:
        raise InputError(f"no bundled object {name!r}; valid names are {choices(sorted(BUNDLED))}")
    return Path(str(resources.files("handlegrasp") / "assets" / BUNDLED[name]))
