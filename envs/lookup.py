"""Name lookups in a compiled scene, for the entities that named the elements."""

from __future__ import annotations

from typing import Any

from envs.errors import TrialError

__all__ = ["element_id"]


def element_id(model: Any, kind: Any, name: str) -> int:
    """The index of the ``kind`` (a ``mujoco.mjtObj``) element called ``name`` in the compiled
    ``model`` (a ``mujoco.MjModel``).

    Raises
    ------
    TrialError
        The model has no such element (an internal error: an entity and its scene disagree).
    """
    import mujoco

    i = mujoco.mj_name2id(model, kind, name)
    if i < 0:
        raise TrialError(f"internal: the compiled scene has no {kind.name} named {name!r}")
    return int(i)
