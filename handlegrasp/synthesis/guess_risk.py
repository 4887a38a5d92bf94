"""Ranking grasps on a single view so that they hold when the guessed contacts are wrong.

On one depth view a contact on a part's fitted unseen side is a guess (``GraspPlan.observed``
False): the true surface there may lie centimetres away and face another way. The harness
closes a guessed finger along its planned line until it touches (the depth error is taken up
by the closing), but the normal of the face it then touches is not the planned one, and a
finger whose push leaves the true friction cone slips.

A contact whose normal is known only to within an angle ``tilt`` transmits, whatever the true
normal within that angle is, the forces of the planned cone shrunk by ``tilt``: the cone of
half-angle ``atan(mu) - tilt`` about the planned normal (the worst case).
:func:`robust_limited_reach` is the finger-limited task reach
(:func:`handlegrasp.forceclosure.quality.finger_limited_reach`) with the guessed contacts'
cones so shrunk: it ranks a set whose weight is held by its observed contacts and
its guessed fingers' squeeze above one that leans on friction at a guess. It is the ranking
key of the pinch search when the problem marks guessed faces (``Problem.guess``); the grasp's
``quality`` stays the nominal reach.

:data:`GUESS_TRUST` is the share of its cone's half-angle a guess keeps: 0, a guess taken to
push along its normal only. The fitted normals of the benchmark's views are off by a median of
about 25 degrees (measured against the true meshes: CHANGELOG.md), about the whole cone of
``mu = 0.5`` (26.6 degrees), so a guess's friction cannot be counted on; a guess's normal push
can, the closing finger taking up the depth error. Two shares were measured on the view bench
(CHANGELOG.md): 0.5 (13 degrees of error) moved too few plans to matter, 0 is kept.
"""

from __future__ import annotations

import math

import numpy as np

from handlegrasp.forceclosure.quality import limited_reach_program
from handlegrasp.forceclosure.wrenches import edge_wrenches

__all__ = ["GUESS_TRUST", "robust_mu", "robust_limited_reach"]

#: The share of its friction cone's half-angle a guessed contact keeps in the ranking.
GUESS_TRUST = 0.0
#: The least friction coefficient a shrunk cone keeps (a nearly frictionless contact; 0 would
#: make the pyramid's edges coincide).
MU_FLOOR = 1e-3


def robust_mu(mu: float, trust: float = GUESS_TRUST) -> float:
    """The friction coefficient of the cone of half-angle ``trust * atan(mu)``: the cone
    ``atan(mu)`` shrunk by a normal error of ``(1 - trust) atan(mu)`` (at least
    :data:`MU_FLOOR`)."""
    return max(math.tan(trust * math.atan(mu)), MU_FLOOR)


def robust_limited_reach(points: np.ndarray, normals: np.ndarray, guess: np.ndarray, mu: float,
                         edges: int, center: np.ndarray, scale: float, directions: np.ndarray,
                         trust: float = GUESS_TRUST) -> float:
    """Largest multiple of every task wrench held with unit normal force per finger when the
    contacts ``guess`` marks keep only ``trust`` of their cones (module docstring).

    Parameters
    ----------
    points, normals : (n, 3) float
        Contacts and unit outward normals.
    guess : (n,) bool
        The guessed contacts.
    mu : float
        The friction coefficient (of the observed contacts; the guesses get :func:`robust_mu`).
    edges : int
        Friction pyramid sides.
    center : (3,) float
        Moment reference (where the weight acts).
    scale : float
        Length dividing the moments.
    directions : (d, 6) float
        Task wrenches.
    trust : float
        The share of the cone's half-angle a guess keeps, in [0, 1].

    Returns
    -------
    float
        ``t >= 0``; 0 when some direction cannot be held at all (or HiGHS fails).
    """
    guess = np.asarray(guess, dtype=bool)
    mus = np.where(guess, robust_mu(mu, trust), mu)
    w = np.empty((len(points), edges, 6))
    for value in np.unique(mus):
        rows = mus == value
        w[rows] = edge_wrenches(points[rows], normals[rows], float(value), edges, center, scale)
    # a unit edge force pushes its normal by 1 / sqrt(1 + mu_i^2): the normal limit per finger
    result = limited_reach_program(w.reshape(-1, 6).T, directions, len(points), edges,
                                   np.sqrt(1.0 + mus * mus))
    return float(max(result.x[-1], 0.0)) if result.status == 0 else 0.0

