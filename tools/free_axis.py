"""The free axis of a two-pinch grasp: how much of the shake's moment about it the fingers can
resist at most (issue 14, loop handles).

    PYTHONPATH=. python tools/free_axis.py RESULTS/trials.jsonl [--object 'synthetic/bag*']

Two pinches (two pairs of facing fingers) touch the object near two points, and every normal
force of a pinch across a round bar passes through the bar's axis: about the line through the
two pinches' midpoints only friction at the bar's radius (and MuJoCo's torsional friction)
resists. For each trial of the run this prints that line's distance from the centre of mass,
the largest moment the fingers could exert about it (each finger at the hand's force limit,
anywhere in its friction cone, ignoring everything else the grasp must also hold: an upper
bound) and the moment the harness's shake asks for about it: the weight and the linear shake
(``shake_amplitude`` at ``shake_frequency`` along every world axis at once) acting at the
centre of mass, and the angular shake (``shake_rotation``; each trial draws its axis, this
takes the worst) on the object's inertia about the line. A ratio below 1 means the grasp
cannot hold the object still in the hand however the finger forces are spread; the object
swings about the line.

The mass, centre of mass and inertia are the harness's (``envs.objects.mass_properties`` with
the bench's mass model); a mesh that is not watertight and not a shell is taken as its convex
hull here. Trials whose grasp is not two pinches (two pairs of fingers, each pair's line
inside both its friction cones) get no ratio.

The last column (every trial) is :func:`shake_score` times the squeeze each finger gets, in
weights: the share of the whole shake (weight, linear and angular, about every axis at once,
the same friction carrying all of it) the hand's squeeze holds; below 1 it cannot.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Swing:
    """The free axis of a two-pinch grasp against the shake (SI units: m, N m).

    Attributes
    ----------
    origin, axis : (3,) float
        A point of the line through the two pinches' midpoints, and its unit direction.
    offset : float
        Distance of the centre of mass from the line (m).
    capacity : float
        Largest moment (N m) the fingers can exert about the line, the smaller of its two
        senses (the shake turns both ways).
    linear, angular : float
        Peak moment (N m) about the line of the weight plus the linear shake at the centre of
        mass, and of the angular shake on the inertia about the line.
    """

    origin: np.ndarray
    axis: np.ndarray
    offset: float
    capacity: float
    linear: float
    angular: float

    @property
    def ratio(self) -> float:
        """capacity / (linear + angular): below 1 the grasp cannot hold the object still."""
        return self.capacity / max(self.linear + self.angular, 1e-12)


def pinches(points: np.ndarray, normals: np.ndarray, mu: float) -> list[tuple[int, int]] | None:
    """The two pinches of a (4, 3) contact set, or None when it is not two pinches.

    A pinch is two fingers whose connecting line lies within ``atan(mu)`` of both inward
    normals (inside both friction cones: the rule of ``handlegrasp.synthesis.pinch``). Of the
    three ways to pair four fingers, those whose both pairs are pinches; among them the one
    whose pairs face each other most (the smallest sum of the pairs' normal cosines).
    """
    p, n = np.asarray(points, dtype=float), np.asarray(normals, dtype=float)
    if p.shape != (4, 3) or n.shape != (4, 3):
        return None
    cone = math.cos(math.atan(mu))

    def pinch(i: int, j: int) -> bool:
        d = p[j] - p[i]
        length = float(np.linalg.norm(d))
        return length > 0 and min(float(-d @ n[i]), float(d @ n[j])) > cone * length

    options = [o for o in (((0, 1), (2, 3)), ((0, 2), (1, 3)), ((0, 3), (1, 2)))
               if all(pinch(i, j) for i, j in o)]
    if not options:
        return None
    return list(min(options, key=lambda o: sum(float(n[i] @ n[j]) for i, j in o)))


def axis_capacity(points: np.ndarray, normals: np.ndarray, mu: float, force: float,
                  origin: np.ndarray, axis: np.ndarray, torsional: float = 0.0,
                  ) -> tuple[float, float]:
    """Largest moments (N m) about the line ``origin + s axis`` in its two senses.

    Each of the (n, 3) contacts pushes with a normal force of at most ``force`` (N) along
    ``-normal`` plus friction up to ``mu`` times it in any tangent direction (the Coulomb cone),
    and a torsional moment of up to ``torsional`` (m) times it about its normal. Fingers push
    or do nothing, so each sense takes the positive part of what each finger can give it:
    ``force * (-n.w + mu |w - (n.w) n| + torsional |n.u|)`` with ``w = u x (p - origin)``.
    Nothing else the grasp must hold is asked of the fingers meanwhile: an upper bound.
    """
    p = np.asarray(points, dtype=float)
    n = np.asarray(normals, dtype=float)
    u = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    w = np.cross(u, p - np.asarray(origin, dtype=float))  # moment about u per unit force
    along = np.einsum("ij,ij->i", n, w)
    tangent = np.linalg.norm(w - along[:, None] * n, axis=1)
    twist = torsional * np.abs(n @ u)
    plus = np.maximum(-along + mu * tangent + twist, 0.0).sum()
    minus = np.maximum(along + mu * tangent + twist, 0.0).sum()
    return float(force * plus), float(force * minus)


def shake_demand(mass: float, com: np.ndarray, inertia: np.ndarray, origin: np.ndarray,
                 axis: np.ndarray, acceleration: float, angular: float,
                 gravity: float = 9.81) -> tuple[float, float]:
    """Peak moments (N m) about the line ``origin + s axis`` the object's motion asks for.

    Linear: the weight (along world -z) plus an acceleration of up to ``acceleration`` (m/s^2)
    along each world axis at once, at the centre of mass ``com``: the largest
    ``m (a - g z).(u x r)`` over the cube, ``m (acceleration |u x r|_1 + g |(u x r)_z|)``.
    Angular: an angular acceleration of ``angular`` (rad/s^2) about any axis on the (3, 3)
    inertia about the centre of mass moved to the line's origin (parallel axes):
    ``angular |I_o u|``.
    """
    u = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    r = np.asarray(com, dtype=float) - np.asarray(origin, dtype=float)
    lever = np.cross(u, r)
    linear = mass * (acceleration * float(np.abs(lever).sum()) + gravity * abs(float(lever[2])))
    about_origin = np.asarray(inertia, dtype=float) + mass * (float(r @ r) * np.eye(3)
                                                              - np.outer(r, r))
    return float(linear), float(angular * np.linalg.norm(about_origin @ u))


def swing(points: np.ndarray, normals: np.ndarray, mu: float, force: float, mass: float,
          com: np.ndarray, inertia: np.ndarray, config: Any) -> Swing | None:
    """:class:`Swing` of a (4, 3) two-pinch grasp in world metres; None when it is not one.

    ``config`` is the trial's ``envs.TrialConfig`` (its shake and torsional friction).
    """
    pairs = pinches(points, normals, mu)
    if pairs is None:
        return None
    p = np.asarray(points, dtype=float)
    a, b = (p[list(pair)].mean(axis=0) for pair in pairs)
    if np.linalg.norm(b - a) < 1e-9:
        return None
    u = (b - a) / np.linalg.norm(b - a)
    r = np.asarray(com, dtype=float) - a
    omega = 2.0 * math.pi * config.shake_frequency
    cap = min(axis_capacity(p, normals, mu, force, a, u, config.torsional_friction))
    linear, angular = shake_demand(mass, com, inertia, a, u, config.shake_amplitude * omega ** 2,
                                   config.shake_rotation * omega ** 2)
    return Swing(a, u, float(np.linalg.norm(r - (r @ u) * u)), cap, linear, angular)


def shake_score(points: np.ndarray, normals: np.ndarray, mu: float, mass: float,
                com: np.ndarray, inertia: np.ndarray, config: Any, edges: int = 8) -> float:
    """Largest multiple of the harness's whole lift-and-shake demand that ``(n, 3)`` contacts
    hold at once with unit normal force per finger, in weights (world metres, +z up).

    The demand is the wrench the fingers must give, about the centre of mass ``com``: the
    weight plus the linear shake (``shake_amplitude * omega^2`` along every world axis at
    once) as a force, and the angular shake (``shake_rotation * omega^2``) on the (3, 3)
    inertia ``inertia`` as a moment. Each trial draws its rotation axis; this asks for the
    cube of angular accelerations that contains every axis (up to sqrt(3) too much on a
    diagonal), so the demand set is a product of two cubes and holding its 64 vertices holds
    it all (:func:`handlegrasp.forceclosure.quality.finger_limited_reach`, friction pyramids
    of ``edges`` sides). Unlike :func:`swing` it asks the same friction to carry the weight,
    the shake and the moments together, about every axis. Multiply by the squeeze each finger
    gets, in weights, for the margin: below 1 the hand's squeeze cannot hold the demand.
    """
    from handlegrasp.forceclosure.quality import finger_limited_reach

    omega = 2.0 * math.pi * config.shake_frequency
    weight = mass * 9.81
    linear = config.shake_amplitude * omega ** 2 / 9.81  # in g
    angular = config.shake_rotation * omega ** 2
    cube = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])
    moments = (cube * angular) @ np.asarray(inertia, dtype=float).T / weight  # (8, 3) m
    dirs = np.array([np.r_[np.array([0.0, 0.0, 1.0]) + linear * c, m]
                     for c in cube for m in moments])  # (64, 6): force in weights, moment in m
    return finger_limited_reach(np.asarray(points, dtype=float), np.asarray(normals, dtype=float),
                                mu, edges, np.asarray(com, dtype=float), 1.0, dirs)


def squeeze_weights(mass: float, config: Any) -> float:
    """Each finger's squeeze in weights: ``force_limit * squeeze_depth / finger_stiffness_gap``
    over ``m g`` (2.4 for an object heavy enough that its limit is ``force_weight`` weights)."""
    return (config.force_limit(mass) * config.squeeze_depth / config.finger_stiffness_gap
            / (mass * 9.81))


def _world(mesh: Any, contacts: np.ndarray, normals: np.ndarray, cfg: Any,
           ) -> tuple[Any, np.ndarray, np.ndarray]:
    """The mesh, contacts and normals as the harness places them (scaled, up along +z)."""
    from envs.objects import up_rotation

    turn = up_rotation(np.asarray(cfg.up, dtype=float))
    world = mesh.copy()
    world.apply_scale(cfg.scale)
    world.vertices = world.vertices @ turn.T
    return world, (contacts * cfg.scale) @ turn.T, normals @ turn.T


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trials", help="a bench run's trials.jsonl")
    parser.add_argument("--object", action="append", default=None,
                        help="only objects whose corpus/name matches (shell pattern, repeatable)")
    parser.add_argument("--planner", default="handle")
    parser.add_argument("--executed", action="store_true",
                        help="the misplaced hand's contacts (default: the planned ones)")
    args = parser.parse_args()

    from benchmarks.corpora import get_corpus
    from benchmarks.mass import trial_mass
    from envs.config import TrialConfig
    from envs.objects import mass_properties

    with open(args.trials) as f:
        records = [r for r in map(json.loads, f) if r["planner"] == args.planner
                   and r.get("contacts") is not None and (args.object is None or any(
                       fnmatch.fnmatch(f"{r['corpus']}/{r['object']}", pat)
                       for pat in args.object))]
    cache: dict[str, Any] = {}
    totals: dict[str, list[float]] = {}
    print("object                        seed       strategy  reason            offset   "
          "capacity  linear  angular  ratio  shake@squeeze")
    for rec in records:
        uid = f"{rec['corpus']}/{rec['object']}"
        if uid not in cache:
            obj = next(o for o in get_corpus(rec["corpus"]).objects(None)
                       if o.name == rec["object"])
            mesh = obj.mesh()
            cfg, _ = trial_mass(obj, mesh, TrialConfig(), rec.get("mass_model") or "realistic")
            world, _, _ = _world(mesh, np.zeros((1, 3)), np.zeros((1, 3)), cfg)
            hulls = () if world.is_watertight else (np.asarray(world.convex_hull.vertices),)
            cache[uid] = (obj, mesh, cfg, mass_properties(world, hulls, cfg))
        obj, mesh, cfg, (mass, com, inertia) = cache[uid]
        key = "executed_" if args.executed else ""
        _, c, n = _world(mesh, np.array(rec[key + "contacts"]), np.array(rec[key + "normals"]),
                         cfg)
        s = swing(c, n, float(rec["sim"].get("mu", 0.5)), cfg.force_limit(mass), mass, com,
                  inertia, cfg)
        strategy = (rec.get("plan_info") or {}).get("strategy")
        margin = shake_score(c, n, float(rec["sim"].get("mu", 0.5)), mass, com, inertia,
                             cfg) * squeeze_weights(mass, cfg)
        if s is None:
            print(f"{uid:29s} {rec['seed']:10d} {strategy!s:9s} {rec['reason']!s:17s} "
                  f"not two pinches {'':37s} {margin:6.2f}")
            continue
        totals.setdefault(uid, []).extend([s.ratio, float(rec["success"])])
        print(f"{uid:29s} {rec['seed']:10d} {strategy!s:9s} {rec['reason']!s:17s} "
              f"{s.offset * 100:5.1f} cm {s.capacity:7.3f} {s.linear:7.3f} {s.angular:8.3f} "
              f"{s.ratio:6.2f} {margin:6.2f}")
    print("\nper object: median ratio, held")
    for uid, vals in totals.items():
        ratios, held = vals[0::2], vals[1::2]
        print(f"{uid:29s} {float(np.median(ratios)):5.2f}  {int(sum(held))}/{len(held)}")


if __name__ == "__main__":
    main()
