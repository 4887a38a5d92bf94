"""The trial's scripted motion: :class:`ScriptedPolicy`, closing, squeeze, lift, shake, hold.

The timeline is ``TrialConfig.phases`` (docs/ARCHITECTURE.md, "Trial protocol"); every ramp is
the minimum-jerk :func:`smooth`, so no target jumps.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from envs.config import TrialConfig

if TYPE_CHECKING:
    from envs.env import GraspEnv

__all__ = ["ScriptedPolicy", "smooth"]


class ScriptedPolicy:
    """The trial's motion: closing, squeeze, lift, shake (ramped in and out), hold.

    Closing: every finger is at each moment the same distance ``D(t)`` short of its planned
    contact (``D`` ramps from the largest start gap to ``-overtravel``), so the fingers arrive
    together; a finger whose contact is a guess (``observed`` False: on a fitted unseen side)
    ramps on to ``-guess_search``, since the true surface may lie that far beyond the guess, and
    closes until it touches. When ``env`` is passed to :meth:`__call__`, a finger that touches
    the object is latched: its target becomes its joint position at the touch plus
    ``squeeze_depth``, so each finger presses with the same preload measured from where the
    surface really is (the hulls may sit a little off the mesh), whatever its start gap. The
    shake's phases and rotation axis are drawn from ``seed``.

    Parameters
    ----------
    gaps : (n,) float
        Distance of each fingertip from its contact along its closing direction at the start.
    config : TrialConfig
    seed : int
    observed : (n,) bool or None
        Per finger, whether its contact was seen (None: all).
    """

    def __init__(self, gaps: np.ndarray, config: TrialConfig, seed: int = 0,
                 observed: np.ndarray | None = None) -> None:
        self.gaps = np.asarray(gaps, dtype=float).reshape(-1)
        self.over = config.overtravels(np.ones(len(self.gaps), dtype=bool) if observed is None
                                       else observed)
        self.travel = self.gaps + self.over
        self.latched = np.full(len(self.gaps), np.nan)
        self.config = config
        self.phases = config.phases
        rng = np.random.default_rng(seed)
        self.phase = rng.uniform(0.0, 2.0 * np.pi, size=4)
        axis = rng.normal(size=3)
        self.axis = axis / np.linalg.norm(axis)

    @classmethod
    def from_env(cls, env: GraspEnv, seed: int = 0) -> ScriptedPolicy:
        """The policy for the task loaded in ``env``."""
        return cls(env.scene.meta["gap"], env.config, seed, env.scene.meta.get("observed"))

    def fingers(self, t: float, env: GraspEnv | None = None) -> np.ndarray:
        """(n,) finger joint targets at time ``t`` (latching touches seen in ``env``)."""
        c = self.config
        start = float(self.gaps.max())
        d = start - (start + self.over) * smooth(t / c.close_time)
        ramp = np.clip(self.gaps - d, 0.0, self.travel)
        if env is not None and t <= self.phases.gravity_on + 1e-9:
            new = env.fingers_in_contact() & np.isnan(self.latched)
            if new.any():
                q = env.data.qpos[env.scene.joint_qpos]
                self.latched[new] = np.minimum(q[new] + c.squeeze_depth, self.travel[new])
        return np.where(np.isnan(self.latched), ramp, self.latched)

    def __call__(self, t: float, env: GraspEnv | None = None) -> np.ndarray:
        """Action (n + 6,) for GraspEnv at time ``t``."""
        c, p = self.config, self.phases
        fingers = self.fingers(t, env)
        offset = np.zeros(3)
        offset[2] = c.lift_height * smooth((t - p.lift[0]) / c.lift_time)
        rotvec = np.zeros(3)
        s0, s1 = p.shake
        if s0 <= t <= s1 and c.shake_time > 0:
            ramp = max(c.shake_ramp, 1e-9)
            envelope = smooth((t - s0) / ramp) * smooth((s1 - t) / ramp)
            w = 2.0 * np.pi * c.shake_frequency * (t - s0)
            offset += envelope * c.shake_amplitude * np.sin(w + self.phase[:3])
            rotvec = envelope * c.shake_rotation * math.sin(w + self.phase[3]) * self.axis
        return np.concatenate([fingers, offset, rotvec])


def smooth(u: float) -> float:
    """Minimum-jerk ramp from 0 (u <= 0) to 1 (u >= 1)."""
    u = min(max(u, 0.0), 1.0)
    return u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
