"""The contacts a trial executes: the planned ones after the hand's placement error
(:func:`perturb_hand`), and the share of them on an object's labelled handle
(:func:`handle_contact_rate`).
"""

from __future__ import annotations

import numpy as np
import trimesh

from .corpora.base import BenchObject

__all__ = ["closest_faces", "handle_contact_rate", "perturb_hand", "ROTATION_SIGMA"]


def closest_faces(mesh: trimesh.Trimesh, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Closest surface point and its face for each of a few points (exact:
    :func:`handlegrasp.geometry.closest_point`).

    Returns (k, 3) points and (k,) int faces.
    """
    from handlegrasp.geometry import closest_point

    near, _, faces = closest_point(mesh, points)
    return near, faces


def handle_contact_rate(obj: BenchObject, mesh: trimesh.Trimesh,
                        contacts: np.ndarray) -> float | None:
    """Fraction of contacts whose nearest face belongs to the true handle (None: no labels)."""
    if not obj.labelled:
        return None
    _, faces = closest_faces(mesh, contacts)
    return float(np.mean(obj.face_labels[faces] == obj.handle_label))


#: std (radians) of the rotation of the hand placement, about a random axis through the
#: contacts' centre (the translation's std is the task's ``perturbation``).
ROTATION_SIGMA = np.radians(2.0)


def perturb_hand(mesh: trimesh.Trimesh, contacts: np.ndarray, normals: np.ndarray,
                 sigma: float, rng: np.random.Generator,
                 rotation_sigma: float = ROTATION_SIGMA,
                 observed: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Misplace the whole hand a little: one rigid motion for every fingertip, as a real hand
    is misplaced (a translation of std ``sigma`` per axis, metres, and a rotation of std
    ``rotation_sigma`` about the contacts' centre).

    Each finger keeps its (rotated) approach direction and touches where that line now meets
    the surface (the crossing nearest the moved contact; where it misses, for instance off the
    side of a thin part, the nearest surface point). Opposing fingers stay opposed, so a pinch
    across a pencil stays a pinch, while independent offsets per finger would break it.

    A contact that ``observed`` ((n,) bool; None: all) flags False is a guess at a side the
    planner did not see. It moves with the hand and is not put on the surface: the harness
    does not know better than the planner where the unseen surface is (it may lie centimetres
    off the guess, on either side). That finger starts farther out and closes along its line
    until it touches (``envs.TrialConfig.guess_search``).

    Returns (n, 3) contacts and (n, 3) unit approach directions (outward, the harness's
    ``normals``).
    """
    from handlegrasp.geometry import line_crossings

    c = np.asarray(contacts, dtype=float)
    n = np.asarray(normals, dtype=float)
    if sigma <= 0 and rotation_sigma <= 0:
        return c, n
    axis = rng.normal(size=3)
    angle = rng.normal(scale=rotation_sigma) if rotation_sigma > 0 else 0.0
    rot = _rotation(axis / np.linalg.norm(axis), angle)
    offset = rng.normal(scale=sigma, size=3) if sigma > 0 else np.zeros(3)
    centre = c.mean(axis=0)
    moved = centre + (c - centre) @ rot.T + offset
    directions = n @ rot.T
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    seen = np.ones(len(c), dtype=bool) if observed is None else np.asarray(observed, dtype=bool)
    hits = moved.copy()
    if seen.any():
        on, _ = line_crossings(mesh, moved[seen], directions[seen],
                               reach=10.0 * max(sigma, 1e-3))
        miss = np.isnan(on).any(axis=1)
        if miss.any():
            on[miss] = closest_faces(mesh, moved[seen][miss])[0]
        hits[seen] = on
    return hits, directions


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` about the unit ``axis`` (Rodrigues)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)
