"""GraspEnv: the trial scene as a ``dm_env.Environment`` a policy can drive.

Actions, one vector of ``n + 6`` numbers (see :meth:`GraspEnv.action_spec`):

- ``[0:n]`` finger targets, metres along each closing direction (0 = start, ``travel`` = fully
  closed; the actuator presses with its force limit when the object stops the finger);
- ``[n:n+3]`` hand target position offset from its start (world frame, metres, within +-1 m);
- ``[n+3:n+6]`` hand target rotation vector (world frame, radians, each within +-pi, about the
  start position).

An action outside the bounds of :meth:`GraspEnv.action_spec` is clipped to them element-wise (as
a policy's raw output usually is); an action of the wrong shape or with a non-finite number
raises :class:`~envs.errors.TrialError`.

Episodes follow ``dm_env``'s contract: :meth:`GraspEnv.reset` returns a FIRST timestep, then
:meth:`GraspEnv.step` returns MID timesteps until a LAST one. The first ``step`` of a new
environment (or after :meth:`GraspEnv.load`), and the ``step`` after a LAST timestep, start a new
episode instead: they ignore the action and return what :meth:`GraspEnv.reset` would.

Gravity follows the trial's timeline (docs/ARCHITECTURE.md, "Trial protocol"): off until
``config.phases.gravity_on``, then on. Until then the object is also welded in place
(``config.hold_object``, a fixture such as a table would give), so the fingers settle on it
instead of kicking a light object away; the weld is released when gravity comes on, and from then
only the fingers hold it. An episode ends
at ``config.duration`` or when MuJoCo reports an instability (then with discount 0). The reward
is 1 while at least two fingertips touch the object, else 0.
"""

from __future__ import annotations

from typing import Any

import dm_env
import mujoco
import numpy as np
from dm_env import specs

from envs.config import GRAVITY, TrialConfig
from envs.contacts import TipContacts
from envs.decompose import Decomposition, warn_fallback
from envs.errors import TrialError
from envs.refine import refine_scene
from envs.scene import Scene, as_grasp, build_scene, check_on_surface, load_object
from handlegrasp.grasp import Grasp

__all__ = ["GraspEnv", "UNSTABLE_WARNINGS", "HAND_REACH"]

HAND_REACH = 1.0  # m: the hand target stays within this of its start along each axis

UNSTABLE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
)


class GraspEnv(dm_env.Environment):
    """A free-floating n-fingertip hand grasping one object (see the module docstring).

    Parameters
    ----------
    mesh, contacts, normals
        Optional task to load now (else call :meth:`reset` with them): the grasp is a
        :class:`handlegrasp.Grasp` (``normals`` None) or (n, 3) contacts and (n, 3) normals.
    mu
        Friction of the object and the fingertips.
    config
        Every number of the scene and the timeline.
    """

    def __init__(
        self,
        mesh: Any = None,
        contacts: Grasp | Any = None,
        normals: Any = None,
        *,
        mu: float = 0.5,
        config: TrialConfig | None = None,
    ) -> None:
        self.config = config or TrialConfig()
        self._scene: Scene | None = None
        self._data: mujoco.MjData | None = None
        self._time = 0.0
        self._unstable = False
        self._reset_next_step = True
        if mesh is not None:
            self.load(mesh, contacts, normals, mu=mu)

    # --- task ---------------------------------------------------------------------------------
    def load(
        self, mesh: Any, contacts: Grasp | Any, normals: Any = None, *, mu: float = 0.5,
        decomposition: Decomposition | None = None,
    ) -> Scene:
        """Load a task: validate the grasp against the mesh, decompose, build the scene.

        ``contacts`` is a :class:`handlegrasp.Grasp` (``normals`` None; used as it is), or
        (n, 3) contacts with (n, 3) normals, validated here (:func:`envs.scene.as_grasp`). The
        contacts must lie within ``config.surface_tolerance`` of the surface (a guessed
        contact, ``Grasp.observed`` False, anywhere: its finger closes along its line).

        Warns :class:`DecompositionFallbackWarning` when the scene's object is the single-hull
        fallback (CoACD failed).

        Raises
        ------
        TrialError
            No grasp, a bad grasp, a contact off the surface, bad mu, an uncompilable scene.
        """
        if contacts is None or (normals is None and not isinstance(contacts, Grasp)):
            raise TrialError("a task needs a mesh, contacts (n, 3) and normals (n, 3)")
        obj = load_object(mesh)
        grasp = as_grasp(contacts, normals)
        cfg = self.config
        seen = grasp.observed
        # a guess (on a fitted unseen side) may lie anywhere off the surface: its finger closes
        # along its line and touches the object or nothing, as a real hand's would
        tolerance = np.where(seen, cfg.surface_tolerance / cfg.scale, np.inf)
        check_on_surface(obj, grasp.contacts, tolerance)
        # the scene's normals are the grasp's divided by their length once more, as when the
        # scene validated its arrays itself: a trial's last bits stay what they were (CHANGELOG)
        grasp = Grasp.normalised(grasp.contacts, grasp.normals, observed=seen)
        scene = build_scene(obj, grasp, mu=mu, config=self.config, decomposition=decomposition)
        if decomposition is None:
            scene = refine_scene(obj, grasp, mu, scene, cfg)
        dec = scene.decomposition
        if dec.fallback:
            warn_fallback(mesh, obj, dec)
        self._scene = scene
        self._data = mujoco.MjData(self._scene.model)
        self._contacts = TipContacts(scene)
        self._reset_next_step = True
        return self._scene

    @property
    def scene(self) -> Scene:
        if self._scene is None:
            raise TrialError("GraspEnv has no task: call reset(mesh, contacts, normals) first")
        return self._scene

    @property
    def model(self) -> mujoco.MjModel:
        return self.scene.model

    @property
    def data(self) -> mujoco.MjData:
        self.scene  # noqa: B018 (raises without a task)
        assert self._data is not None
        return self._data

    @property
    def time(self) -> float:
        """Simulated time since reset (kept here: MuJoCo resets data.time on a bad state)."""
        return self._time

    @property
    def unstable(self) -> bool:
        return self._unstable

    # --- dm_env -------------------------------------------------------------------------------
    def reset(
        self, mesh: Any = None, contacts: Grasp | Any = None, normals: Any = None, *,
        mu: float = 0.5,
    ) -> dm_env.TimeStep:
        """Start an episode (loading a new task first when one is given: :meth:`load`)."""
        if mesh is not None:
            self.load(mesh, contacts, normals, mu=mu)
        model, data = self.model, self.data
        mujoco.mj_resetData(model, data)
        model.opt.gravity[:] = 0.0
        if self.scene.hold >= 0:
            data.eq_active[self.scene.hold] = 1
        data.mocap_pos[self.scene.mocap] = self.scene.hand_start
        data.mocap_quat[self.scene.mocap] = [1.0, 0.0, 0.0, 0.0]
        mujoco.mj_forward(model, data)
        self._time = 0.0
        self._unstable = False
        self._reset_next_step = False
        return dm_env.restart(self._observation())

    def step(self, action: Any) -> dm_env.TimeStep:
        """Apply ``action`` for ``config.control_dt`` seconds of simulation.

        On a new environment, after :meth:`load` and after a LAST timestep this starts a new
        episode instead (``dm_env``'s contract): the action is ignored and the FIRST timestep of
        :meth:`reset` is returned. The episode's last timestep is LAST with discount 1 at
        ``config.duration`` (a time limit) and discount 0 on a MuJoCo instability.
        """
        if self._reset_next_step:
            return self.reset()
        if not self.advance(action):
            self._reset_next_step = True
            return dm_env.termination(0.0, self._observation())
        obs = self._observation()
        reward = float(self.fingers_in_contact().sum() >= 2)
        if self._time >= self.config.duration - 1e-9:
            self._reset_next_step = True
            return dm_env.truncation(reward, obs)
        return dm_env.transition(reward, obs)

    def advance(self, action: Any) -> bool:
        """:meth:`step` without building the observation (the scripted trial's fast path).

        No episode bookkeeping: it always simulates (the caller resets). ``action`` is clipped
        to :meth:`action_spec`'s bounds. Returns False when MuJoCo reported an instability (then
        :attr:`unstable` is True).
        """
        scene, model, data = self.scene, self.model, self.data
        a = np.asarray(action, dtype=float).reshape(-1)
        n = scene.n_fingers
        if a.shape != (n + 6,) or not np.isfinite(a).all():
            raise TrialError(
                f"action must be {n + 6} finite numbers (n fingers + 6), got shape {a.shape}"
            )
        lo, hi = self._action_bounds()
        a = np.clip(a, lo, hi)
        data.ctrl[:n] = a[:n]
        data.mocap_pos[scene.mocap] = scene.hand_start + a[n : n + 3]
        quat = np.empty(4)
        angle = float(np.linalg.norm(a[n + 3 :]))
        if angle > 0:
            mujoco.mju_axisAngle2Quat(quat, a[n + 3 :] / angle, angle)
        else:
            quat[:] = (1.0, 0.0, 0.0, 0.0)
        data.mocap_quat[scene.mocap] = quat
        if self._time >= self.config.phases.gravity_on - 1e-9:
            model.opt.gravity[:] = (0.0, 0.0, -GRAVITY)
            if scene.hold >= 0:
                data.eq_active[scene.hold] = 0
        steps = self.config.steps_per_control
        mujoco.mj_step(model, data, steps)
        self._time += steps * model.opt.timestep
        if self._check_unstable():
            self._unstable = True
        return not self._unstable

    def observation_spec(self) -> dict[str, specs.Array]:
        n = self.scene.n_fingers
        f = np.float64
        return {
            "fingertip_pos": specs.Array((n, 3), f, "fingertip_pos"),
            "fingertip_force": specs.Array((n,), f, "fingertip_force"),
            "finger_joint": specs.Array((n,), f, "finger_joint"),
            "object_pos": specs.Array((3,), f, "object_pos"),
            "object_quat": specs.Array((4,), f, "object_quat"),
            "object_com": specs.Array((3,), f, "object_com"),
            "hand_pos": specs.Array((3,), f, "hand_pos"),
            "hand_quat": specs.Array((4,), f, "hand_quat"),
            "gravity": specs.Array((), f, "gravity"),
        }

    def action_spec(self) -> specs.BoundedArray:
        """(n + 6,) float64 within bounds: finger targets in [0, travel] (m), hand offset in
        [-1, 1] m per axis, rotation vector in [-pi, pi] rad per component.

        :meth:`step` clips an action outside these bounds to them, element-wise (it does not
        raise); wrong shapes and non-finite numbers raise ``TrialError``.
        """
        lo, hi = self._action_bounds()
        return specs.BoundedArray((len(lo),), np.float64, lo, hi, "action")

    def _action_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper (n + 6,) bounds of an action (see :meth:`action_spec`)."""
        n = self.scene.n_fingers
        lo = np.r_[np.zeros(n), -np.full(3, HAND_REACH), -np.full(3, np.pi)]
        hi = np.r_[self.scene.hand.travel, np.full(3, HAND_REACH), np.full(3, np.pi)]
        return lo, hi

    # --- state --------------------------------------------------------------------------------
    def _observation(self) -> dict[str, np.ndarray]:
        scene, data = self.scene, self.data
        return {
            "fingertip_pos": data.geom_xpos[scene.tip_geoms].copy(),
            "fingertip_force": self.finger_forces(),
            "finger_joint": data.qpos[scene.joint_qpos].copy(),
            "object_pos": data.xpos[scene.object_body].copy(),
            "object_quat": data.xquat[scene.object_body].copy(),
            "object_com": data.xipos[scene.object_body].copy(),
            "hand_pos": data.xpos[scene.hand_body].copy(),
            "hand_quat": data.xquat[scene.hand_body].copy(),
            "gravity": np.array(float(self.model.opt.gravity[2] != 0.0)),
        }

    def finger_forces(self) -> np.ndarray:
        """(n,) float: normal force (N) each fingertip applies to the object."""
        return self._contacts.forces(self.model, self.data)

    def fingers_in_contact(self) -> np.ndarray:
        """(n,) bool: which fingertips touch the object now (no force computation)."""
        return self._contacts.touching(self.data)

    def contact_points(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Fingertip-object contacts: points (k, 3), forces on the object (k, 3), finger (k,)."""
        return self._contacts.points(self.model, self.data)

    def penetrations(self) -> np.ndarray:
        """(n,) float: deepest penetration (m, >= 0) of each fingertip into the object now."""
        return self._contacts.penetrations(self.data)

    def _check_unstable(self) -> bool:
        data = self.data
        if any(data.warning[w].number > 0 for w in UNSTABLE_WARNINGS):
            return True
        return not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all())
