"""The lift-and-shake trial: :func:`run_trial`, a scripted policy on :class:`~envs.env.GraspEnv`.

Close (gravity off) -> squeeze -> gravity on -> lift ``lift_height`` -> shake along every axis
and about a random axis (amplitudes ramped in and out) -> hold. The object's pose is followed in
the hand's frame from the start of the lift; the trial succeeds when at the end it is still
within ``max_displacement`` and ``max_rotation`` of that pose and touched by a fingertip.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from os import PathLike
from typing import Any

import numpy as np

from envs.config import TrialConfig
from envs.env import GraspEnv
from envs.errors import TrialError
from envs.policy import ScriptedPolicy
from envs.scene import as_grasp
from handlegrasp.grasp import Grasp

__all__ = ["run_trial", "TrialResult", "REASONS"]

REASONS = (
    "held", "no_contact", "slipped_on_lift", "dropped_on_shake", "unstable",
    "penetration_at_start",
)


@dataclass(frozen=True)
class TrialResult:
    """Outcome of one trial.

    Attributes
    ----------
    success : bool
        Held through lift and shake (``reason == "held"``).
    lifted : bool
        Still held at the end of the lift.
    reason : str
        One of :data:`REASONS`.
    displacement, rotation : float
        Largest displacement (m) and rotation (rad) of the object in the hand frame, relative to
        its pose at the start of the lift (0 when the lift was never reached).
    sim_time, wall_time : float
        Simulated seconds and wall-clock seconds of the whole trial (scene building included).
    final_pose : (7,) float
        Object position and quaternion (w, x, y, z) at the end, world frame.
    n_hulls : int
        Convex hulls the simulated object is made of.
    fallback : bool
        True when CoACD failed and ONE convex hull of the whole mesh stood in for the object
        (its concavities filled: the trial did not test the planned grasp). Such a trial also
        warns :class:`~envs.decompose.DecompositionFallbackWarning`.
    decomposition : dict
        :meth:`envs.decompose.Decomposition.info` of the simulated hulls (``method``,
        ``errors``...), the CoACD ``threshold`` used and, when a finer decomposition was asked
        for and failed (the coarser hulls were kept), its ``refine_errors``.
    fingertip_radii : tuple of float
        Radius of each fingertip (m); smaller than the nominal one where a finger had to be made
        thinner to start clear of the object (``TrialConfig.adapt_radius``).
    fingertip_radius : float
        The nominal fingertip radius (m) of the trial, which ``fingertip_radii`` are compared to.
    """

    success: bool
    lifted: bool
    reason: str
    displacement: float
    rotation: float
    sim_time: float
    wall_time: float
    n_hulls: int = 0
    fallback: bool = False
    decomposition: dict[str, Any] = field(default_factory=dict)
    n_fingers: int = 0
    mass: float = 0.0
    force_limit: float = 0.0
    fingers_at_lift: int = 0
    final_pose: np.ndarray = field(default_factory=lambda: np.zeros(7))
    mu: float = 0.0
    seed: int = 0
    rrd: str | None = None
    fingertip_radii: tuple[float, ...] = ()
    fingertip_radius: float = 0.0

    @property
    def thinned_fingers(self) -> int:
        """How many fingertips were made thinner than the nominal radius to start clear."""
        return sum(r < self.fingertip_radius - 1e-12 for r in self.fingertip_radii)

    def __post_init__(self) -> None:
        if self.reason not in REASONS:
            raise TrialError(f"TrialResult.reason must be one of {REASONS}, got {self.reason!r}")
        if self.success != (self.reason == "held"):
            raise TrialError(f"success={self.success} contradicts reason {self.reason!r}")
        pose = np.asarray(self.final_pose, dtype=float).reshape(-1)
        if pose.shape != (7,):
            raise TrialError(f"final_pose must be (7,), got {pose.shape}")
        object.__setattr__(self, "final_pose", pose)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        out = {k: getattr(self, k) for k in self.__dataclass_fields__}
        out["final_pose"] = self.final_pose.tolist()
        for k in ("displacement", "rotation", "sim_time", "wall_time", "mass", "force_limit"):
            out[k] = float(out[k])
        return out


def run_trial(
    mesh_or_path: Any,
    contacts: Grasp | Any,
    normals: Any = None,
    *,
    mu: float = 0.5,
    seed: int = 0,
    config: TrialConfig | None = None,
    rrd: str | PathLike[str] | None = None,
) -> TrialResult:
    """Execute a grasp in MuJoCo: close, lift, shake, hold; score it.

    Parameters
    ----------
    mesh_or_path
        The object (anything ``handlegrasp.load_mesh`` takes), in units of ``config.scale``.
    contacts : Grasp or (n, 3) float
        The grasp in the mesh's coordinates: a :class:`handlegrasp.Grasp` (a planner's, used as
        it is), or its contacts, with ``normals``.
    normals : (n, 3) float or None
        With array ``contacts``: their normals, pointing OUT of the object (validated here,
        once, and made unit: :func:`envs.scene.as_grasp`). None with a Grasp.
    mu
        Friction coefficient of object and fingertips (the planner's mu).
    seed
        Draws the shake's phases and axis (and the contact noise ``config.seed_perturbation``).
    config
        Every number of the trial (:class:`~envs.config.TrialConfig`).
    rrd
        Write a rerun recording of the trial to this path.

    Warns
    -----
    DecompositionFallbackWarning
        CoACD failed and one convex hull of the whole mesh stands in for the object (the
        result's ``fallback`` is True); the message names the mesh and CoACD's errors.

    Raises
    ------
    TrialError
        Bad contacts/normals (shape, NaN, farther than ``surface_tolerance`` from the surface),
        bad mu or an uncompilable scene.
    """
    start = time.perf_counter()
    config = config or TrialConfig()
    if not isinstance(seed, int | np.integer):
        raise TrialError(f"seed must be an int, got {seed!r}")
    rng = np.random.default_rng(int(seed))
    grasp = as_grasp(contacts, normals)
    if config.seed_perturbation > 0:
        c = grasp.contacts
        grasp = Grasp(c + rng.normal(scale=config.seed_perturbation / config.scale, size=c.shape),
                      grasp.normals, observed=grasp.observed)
    env = GraspEnv(mesh_or_path, grasp, mu=mu, config=config)
    scene = env.scene
    recorder = None
    if rrd is not None:
        from envs.replay import TrialRecorder

        recorder = TrialRecorder(rrd, scene, config)
    env.reset()
    base = {
        "n_hulls": scene.n_hulls, "fallback": scene.decomposition.fallback,
        "decomposition": {**scene.decomposition.info(),
                          "threshold": scene.meta["coacd_threshold"],
                          **({"refine_errors": list(scene.meta["refine_errors"])}
                             if scene.meta.get("refine_errors") else {})},
        "n_fingers": scene.n_fingers,
        "mass": scene.mass, "force_limit": scene.hand.force_limit, "mu": float(mu),
        "seed": int(seed), "rrd": None if rrd is None else str(rrd),
        "fingertip_radii": tuple(float(r) for r in scene.hand.radii),
        "fingertip_radius": float(scene.hand.radius),
    }

    def finish(reason: str, lifted: bool, disp: float, rot: float, fingers: int) -> TrialResult:
        obs = env._observation()  # noqa: SLF001
        result = TrialResult(
            success=reason == "held", lifted=lifted, reason=reason, displacement=disp,
            rotation=rot, sim_time=env.time, wall_time=time.perf_counter() - start,
            fingers_at_lift=fingers,
            final_pose=np.r_[obs["object_pos"], obs["object_quat"]], **base,
        )
        if recorder is not None:
            recorder.finish(result)
        return result

    if recorder is not None:
        recorder.log(env)
    if (env.penetrations() > config.penetration_tolerance).any():
        return finish("penetration_at_start", False, 0.0, 0.0, 0)

    policy = ScriptedPolicy.from_env(env, seed)
    phases = config.phases
    thr_d, thr_r = config.max_displacement, config.max_rotation
    ref0 = ref = None
    lifted = False
    max_d = max_r = 0.0
    fingers_at_lift = 0
    lost_since: float | None = None
    dt = config.steps_per_control * config.timestep
    end = config.duration - 1e-9
    while env.time < end:
        stable = env.advance(policy(env.time + dt, env))
        t = env.time
        if recorder is not None:
            recorder.log(env)
        if not stable:
            return finish("unstable", lifted, max_d, max_r, fingers_at_lift)
        touching = env.fingers_in_contact()
        pose = _relative_pose(env)
        if ref0 is None and t >= phases.gravity_on - 1e-9:
            if not touching.any():
                return finish("no_contact", False, 0.0, 0.0, 0)
            ref0 = pose
        if ref0 is not None and ref is None and t >= phases.lift[0] - 1e-9:
            d0, r0 = _pose_error(ref0, pose)
            fingers_at_lift = int(touching.sum())
            if d0 > thr_d or r0 > thr_r or not touching.any():
                return finish("slipped_on_lift", False, d0, r0, fingers_at_lift)
            ref = pose
        if ref is None:
            continue
        d, r = _pose_error(ref, pose)
        max_d, max_r = max(max_d, d), max(max_r, r)
        held = d <= thr_d and r <= thr_r and touching.any()
        if not lifted and t >= phases.lift[1] - 1e-9:
            if not held:
                return finish("slipped_on_lift", False, max_d, max_r, fingers_at_lift)
            lifted = True
        # early stop: nothing touches a displaced object; it is falling and cannot come back
        if touching.any() or d <= thr_d:
            lost_since = None
        elif lost_since is None:
            lost_since = t
        elif t - lost_since >= config.lost_time:
            reason = "dropped_on_shake" if lifted else "slipped_on_lift"
            return finish(reason, lifted, max_d, max_r, fingers_at_lift)
    d, r = _pose_error(ref, _relative_pose(env)) if ref is not None else (0.0, 0.0)
    held = d <= thr_d and r <= thr_r and env.fingers_in_contact().any()
    return finish("held" if held else "dropped_on_shake", lifted, max_d, max_r, fingers_at_lift)


def _relative_pose(env: GraspEnv) -> tuple[np.ndarray, np.ndarray]:
    """Object centre of mass (3,) and rotation (3, 3) in the hand base frame."""
    data, scene = env.data, env.scene
    rh = data.xmat[scene.hand_body].reshape(3, 3)
    ro = data.xmat[scene.object_body].reshape(3, 3)
    return rh.T @ (data.xipos[scene.object_body] - data.xpos[scene.hand_body]), rh.T @ ro


def _pose_error(
    a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]
) -> tuple[float, float]:
    """Distance (m) and rotation angle (rad) between two relative poses."""
    d = float(np.linalg.norm(a[0] - b[0]))
    cos = (np.trace(a[1].T @ b[1]) - 1.0) / 2.0
    return d, float(np.arccos(np.clip(cos, -1.0, 1.0)))
