"""How every component benchmark (``python -m benchmarks.NAME``) hands in its table."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["publish"]


def publish(text: str, out: str | os.PathLike[str]) -> None:
    """Print a benchmark's markdown and write it to ``out`` (its folder made if needed)."""
    print(text)
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
