"""Shared fixtures and environment. Tolerances are named constants at the top of each test
file, with their reason (no tolerance is shared between files)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
# $HANDLEGRASP_PSB_SEG points at the data from a checkout that does not sit beside ../shared
PSB_SEG = Path(os.environ.get("HANDLEGRASP_PSB_SEG", SHARED / "data" / "psb-seg"))

os.environ.setdefault("MUJOCO_GL", "osmesa")
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")


@pytest.fixture(scope="session")
def psb_seg() -> Path:
    """The Princeton Segmentation Benchmark subset beside the project, or skip."""
    if not (PSB_SEG / "off").is_dir():
        pytest.skip(f"the Princeton Segmentation Benchmark subset is not at {PSB_SEG}")
    return PSB_SEG
