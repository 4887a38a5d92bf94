"""The installed environment is the locked one, and the lock agrees with pyproject.toml's ranges.

A fresh clone once resolved manifold3d 4.0 instead of the tested 3.5 and silently changed every
benchmark number; a drift in any package that changes results now turns CI red instead.
"""

from __future__ import annotations

import re
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

REPO = Path(__file__).resolve().parents[1]
LOCK = REPO / "requirements.lock"
# the packages whose versions change what the planner, the harness or the bench compute
RESULT_CHANGING = ("mujoco", "coacd", "manifold3d", "trimesh", "numpy", "scipy", "torch",
                   "dm-control", "rerun-sdk")
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==(\S+)$")


def _lock() -> dict[str, Version]:
    pins: dict[str, Version] = {}
    for number, line in enumerate(LOCK.read_text().splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        match = PIN.match(line)
        assert match, f"requirements.lock:{number}: {line!r} is not 'name==version'"
        name = canonicalize_name(match[1])
        assert name not in pins, f"requirements.lock:{number}: {name} is pinned twice"
        pins[name] = Version(match[2])
    return pins


def _requirements() -> list[Requirement]:
    tomllib = pytest.importorskip("tomllib")
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    extras = project.get("optional-dependencies", {})
    return [Requirement(r) for r in [*project["dependencies"], *sum(extras.values(), [])]]


@pytest.mark.parametrize("name", RESULT_CHANGING)
def test_installed_result_changing_packages_are_the_locked_versions(name: str) -> None:
    locked = _lock()[canonicalize_name(name)]
    installed = Version(metadata.version(name))
    # torch's CPU build carries a local label (2.13.0+cpu): the release is what is locked
    assert installed.public == locked.public, (
        f"{name} {installed} is installed but requirements.lock pins {locked}: run `make setup` "
        f"(or, to move to new versions on purpose, `make lock` and `make test`)"
    )


def test_every_dependency_is_locked_within_its_range() -> None:
    pins = _lock()
    for requirement in _requirements():
        name = canonicalize_name(requirement.name)
        assert name in pins, f"{requirement} is in pyproject.toml but not in requirements.lock"
        assert requirement.specifier.contains(pins[name], prereleases=True), (
            f"requirements.lock pins {name}=={pins[name]}, outside pyproject.toml's {requirement}"
        )


def test_every_range_has_an_upper_bound() -> None:
    for requirement in _requirements():
        assert any(s.operator in ("<", "<=", "==", "~=") for s in requirement.specifier), (
            f"{requirement} in pyproject.toml has no upper bound: cap it at the tested major"
        )
