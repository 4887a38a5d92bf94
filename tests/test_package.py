"""The public surface: `from handlegrasp import *` works and every listed name exists, in
`handlegrasp` and in the lazy `envs` package."""

from __future__ import annotations

import subprocess
import sys

import pytest

import handlegrasp


def test_star_import_gives_every_public_name() -> None:
    namespace: dict[str, object] = {}
    exec("from handlegrasp import *", namespace)
    missing = [name for name in handlegrasp.__all__ if name not in namespace]
    assert not missing


def test_import_is_cheap_and_lazy() -> None:
    code = ("import sys, handlegrasp; "
            "print(any(m in sys.modules for m in ('torch', 'mujoco', 'trimesh')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_errors_form_one_family() -> None:
    from handlegrasp import errors

    for name in errors.__all__:
        obj = getattr(errors, name)
        if isinstance(obj, type) and issubclass(obj, Warning):
            assert issubclass(obj, errors.HandleGraspWarning), name
            assert not issubclass(obj, errors.HandleGraspError), name  # not caught as an error
        elif isinstance(obj, type):
            assert issubclass(obj, errors.HandleGraspError), name


def test_envs_submodules_exist_and_unknown_names_are_attribute_errors() -> None:
    import importlib

    import envs

    for name in envs._SUBMODULES:  # noqa: SLF001 (the lazy table itself is under test)
        assert importlib.import_module(f"envs.{name}") is getattr(envs, name)
    assert not hasattr(envs, "geometry")  # a removed submodule, still listed once
    with pytest.raises(AttributeError, match="no attribute 'geometry'"):
        envs.geometry  # noqa: B018


def test_envs_public_names_resolve() -> None:
    import envs

    missing = [name for name in envs.__all__ if not hasattr(envs, name)]
    assert not missing


def test_errors_that_live_with_their_owners_are_in_the_family() -> None:
    # the CLI's handler catches HandleGraspError: the harness's and the bench's errors, and the
    # decomposition's, must stay in the family (bad input also a ValueError)
    import envs
    import handlegrasp
    from benchmarks.errors import BenchError
    from envs.errors import TrialError
    from handlegrasp.decomposition import DecompositionError
    from handlegrasp.errors import HandleGraspError, InputError

    for cls in (TrialError, BenchError):
        assert issubclass(cls, InputError) and issubclass(cls, ValueError), cls
    assert issubclass(DecompositionError, HandleGraspError)
    assert envs.TrialError is TrialError and envs.DecompositionError is DecompositionError
    assert handlegrasp.DecompositionError is DecompositionError
