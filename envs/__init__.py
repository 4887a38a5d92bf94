"""MuJoCo harness for handlegrasp: a CoACD scene, a free-floating n-fingertip hand, and the
lift-and-shake trial that proves a grasp in physics (docs/ARCHITECTURE.md, "Trial protocol").

``import envs`` is cheap: every public name is imported from its module on first use (MuJoCo,
dm_control and rerun are loaded only when a scene, an environment or a replay is made).

``envs.decompose`` is the decomposition module (a submodule binds its own name on the package,
so the name cannot also be its function): call ``envs.decompose.decompose(mesh, config)``.

Main entry points (``grasp`` is a :class:`handlegrasp.Grasp`, a plan's or a planner's; each
also takes ``contacts, normals`` arrays in its place, validated once: ``envs.scene.as_grasp``)::

    envs.run_trial(mesh_or_path, grasp, *, mu=0.5, seed=0, config=None, rrd=None)
        -> envs.TrialResult
    envs.GraspEnv(mesh, grasp, mu=0.5, config=None)               # a dm_env.Environment
    envs.TrialConfig(...)                                         # every number of the trial
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from envs.config import Phases, TrialConfig
    from envs.decompose import Decomposition, DecompositionFallbackWarning, cache_dir
    from envs.env import GraspEnv
    from envs.errors import TrialError
    from envs.policy import ScriptedPolicy
    from envs.reach import fingertip_radius, reachable
    from envs.replay import open_replay, snapshot
    from envs.scene import Scene, build_scene, check_grasp
    from envs.trial import REASONS, TrialResult, run_trial
    from handlegrasp.decomposition import DecompositionError
    from handlegrasp.geometry import closest_point, signed_distance, surface_normals, winding_number

_WHERE = {
    "run_trial": "envs.trial",
    "TrialResult": "envs.trial",
    "REASONS": "envs.trial",
    "ScriptedPolicy": "envs.policy",
    "TrialConfig": "envs.config",
    "Phases": "envs.config",
    "GraspEnv": "envs.env",
    "DecompositionFallbackWarning": "envs.decompose",
    "Scene": "envs.scene",
    "build_scene": "envs.scene",
    "check_grasp": "envs.scene",
    "Decomposition": "envs.decompose",
    "DecompositionError": "handlegrasp.decomposition",
    "TrialError": "envs.errors",
    "cache_dir": "envs.decompose",
    "open_replay": "envs.replay",
    "snapshot": "envs.replay",
    "closest_point": "handlegrasp.geometry",
    "signed_distance": "handlegrasp.geometry",
    "surface_normals": "handlegrasp.geometry",
    "winding_number": "handlegrasp.geometry",
    "reachable": "envs.reach",
    "fingertip_radius": "envs.reach",
}

__all__ = [
    "run_trial",
    "TrialResult",
    "REASONS",
    "ScriptedPolicy",
    "TrialConfig",
    "Phases",
    "GraspEnv",
    "DecompositionFallbackWarning",
    "Scene",
    "build_scene",
    "check_grasp",
    "Decomposition",
    "DecompositionError",
    "TrialError",
    "cache_dir",
    "open_replay",
    "snapshot",
    "closest_point",
    "signed_distance",
    "surface_normals",
    "winding_number",
    "reachable",
    "fingertip_radius",
]


_SUBMODULES = ("config", "decompose", "env", "errors", "examples", "hand", "lookup", "objects",
               "reach", "replay", "scene", "trial")


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f"envs.{name}")
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'envs' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
