"""Replay one bench trial and follow its pinches: why a pinch lets go (issue 14, long tools).

    PYTHONPATH=. python tools/pinch_trace.py RESULTS/trials.jsonl novel/broom-00 910330949

Rebuilds the trial from its record (the executed contacts and normals, the realistic mass)
and prints, every few control steps: each finger's normal force (N); for each pinch (two
fingers whose approach directions face each other) the distance between its fingertip centres
and how far the line through them passes beside the part's axis at that pinch, both in the
object's frame (mm); and the object's rotation in the hand's frame since gravity came on,
split into the twist about the handle axis and the tilt across it (degrees).

A pinch across a round handle of radius ``r`` with fingertips of radius ``R`` whose line passes
``e`` beside the axis meets the surface tilted by ``asin(e / (r + R))``: near or beyond the
friction angle it squeezes the part out sideways, the centres' distance shrinks, and fingers
latched at their touch plus ``squeeze_depth`` reach their targets together and push no more.
The handle axis is taken through the centres of the mesh's cross-sections at the first two
pinches (the mean vertex of the section loop nearest each pinch's midpoint).
"""

from __future__ import annotations

import argparse
import json

import numpy as np


def _pinches(normals: np.ndarray) -> list[tuple[int, int]]:
    """Greedy pairs of fingers whose (n, 3) unit normals face each other most."""
    free, out = list(range(len(normals))), []
    while len(free) >= 2:
        i = free.pop(0)
        j = min(free, key=lambda k: float(normals[i] @ normals[k]))
        if float(normals[i] @ normals[j]) < 0.0:
            free.remove(j)
            out.append((i, j))
    return out


def _beside(a: np.ndarray, b: np.ndarray, origin: np.ndarray, axis: np.ndarray) -> float:
    """Distance between the line through points a, b and the line origin + t axis."""
    u = (b - a) / np.linalg.norm(b - a)
    cross = np.cross(u, axis)
    if np.linalg.norm(cross) < 1e-9:
        return float(np.linalg.norm(np.cross(a - origin, axis)))
    return float(abs((a - origin) @ cross) / np.linalg.norm(cross))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("trials", help="a bench run's trials.jsonl")
    p.add_argument("object", help="corpus/name, e.g. novel/broom-00")
    p.add_argument("seed", type=int)
    p.add_argument("--planner", default="handle")
    p.add_argument("--every", type=int, default=3, help="print every this many control steps")
    p.add_argument("--until", type=float, default=None, help="stop at this time (s)")
    args = p.parse_args()

    from scipy.spatial.transform import Rotation

    from benchmarks.corpora import get_corpus
    from benchmarks.mass import trial_mass
    from envs.config import TrialConfig
    from envs.env import GraspEnv
    from envs.objects import up_rotation
    from envs.trial import ScriptedPolicy, _relative_pose
    from handlegrasp.grasp import Grasp

    corpus, name = args.object.split("/", 1)
    with open(args.trials) as f:
        rec = next(r for r in map(json.loads, f) if r["corpus"] == corpus
                   and r["object"] == name and r["seed"] == args.seed
                   and r["planner"] == args.planner)
    obj = next(o for o in get_corpus(corpus).objects(None) if o.name == name)
    mesh = obj.mesh()
    cfg, weighed = trial_mass(obj, mesh, TrialConfig(), "realistic")
    contacts = np.array(rec["executed_contacts"])
    normals = np.array(rec["executed_normals"])
    env = GraspEnv(mesh, Grasp.normalised(contacts, normals), mu=float(rec.get("mu", 0.5)),
                   config=cfg)
    env.reset()
    scene = env.scene
    pinches = _pinches(scene.normals)
    # the handle axis: through the centres of the mesh's cross-sections at the first two
    # pinches (a pinch's own midpoint lies beside the axis by as much as its line does)
    mids = [contacts[[i, j]].mean(axis=0) for i, j in pinches[:2]]
    if len(mids) < 2:
        raise SystemExit("the grasp has fewer than two pinches")
    along = (mids[1] - mids[0]) / np.linalg.norm(mids[1] - mids[0])
    centres = []
    for mid in mids:
        cut = mesh.section(plane_origin=mid, plane_normal=along)
        loops = [np.asarray(loop)[:-1] for loop in cut.discrete]  # closed: last == first
        centres.append(min((loop.mean(axis=0) for loop in loops),
                           key=lambda c: float(np.linalg.norm(c - mid))))
    turn = up_rotation(np.asarray(cfg.up, dtype=float))
    centres = [(c * cfg.scale) @ turn.T for c in centres]
    axis = (centres[1] - centres[0]) / np.linalg.norm(centres[1] - centres[0])
    print(f"{args.object} seed {args.seed}: {rec['reason']}, mass {weighed.mass:.2f} kg, "
          f"force limit {scene.hand.force_limit:.0f} N, pinches {pinches}, "
          f"start gaps (mm) {np.round(scene.meta['gap'] * 1e3, 1).tolist()}")
    policy = ScriptedPolicy.from_env(env, args.seed)
    dt = cfg.steps_per_control * cfg.timestep
    until = cfg.duration if args.until is None else args.until
    ref, step = None, 0
    xo0 = env.data.xpos[scene.object_body].copy()
    ro0 = env.data.xmat[scene.object_body].reshape(3, 3).copy()
    # the handle axis and pinch midpoints in the object's body frame
    axis_o, origin_o = ro0.T @ axis, ro0.T @ (centres[0] - xo0)
    while env.time < until - 1e-9:
        env.advance(policy(env.time + dt, env))
        step += 1
        pose = _relative_pose(env)
        if ref is None and env.time >= cfg.phases.gravity_on - 1e-9:
            ref = pose
        if step % args.every:
            continue
        xo = env.data.xpos[scene.object_body]
        ro = env.data.xmat[scene.object_body].reshape(3, 3)
        tips = np.array([ro.T @ (env.data.geom_xpos[g] - xo) for g in scene.tip_geoms])
        cols = []
        for i, j in pinches:
            cols.append(f"{i}{j}: apart {np.linalg.norm(tips[i] - tips[j]) * 1e3:5.1f} "
                        f"beside {_beside(tips[i], tips[j], origin_o, axis_o) * 1e3:4.1f}")
        twist = tilt = 0.0
        if ref is not None:
            rv = Rotation.from_matrix(ref[1].T @ pose[1]).as_rotvec()
            along = float(rv @ axis_o)
            twist, tilt = np.degrees(abs(along)), np.degrees(np.linalg.norm(rv - along * axis_o))
        print(f"t={env.time:.3f} {cfg.phases.name_at(env.time):8s} "
              f"F={np.round(env.finger_forces(), 1).tolist()} {' | '.join(cols)} "
              f"twist={twist:.1f} tilt={tilt:.1f}")


if __name__ == "__main__":
    main()
