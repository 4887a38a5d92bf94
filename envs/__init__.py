"""MuJoCo harness for handlegrasp: a CoACD scene, a free-floating n-fingertip hand, and the
lift-and-shake trial that proves a grasp in physics (DESIGN §4)."""

from envs.config import Phases, TrialConfig
from envs.decompose import Decomposition, cache_dir, decompose
from envs.env import GraspEnv
from envs.replay import open_replay, snapshot
from envs.scene import Scene, build_scene, check_grasp
from envs.trial import REASONS, ScriptedPolicy, TrialResult, run_trial

__all__ = [
    "run_trial",
    "TrialResult",
    "TrialConfig",
    "Phases",
    "REASONS",
    "ScriptedPolicy",
    "GraspEnv",
    "Scene",
    "build_scene",
    "check_grasp",
    "decompose",
    "Decomposition",
    "cache_dir",
    "open_replay",
    "snapshot",
]
