"""Pinch geometry on a part: the long axis, edges to keep clear of, flat patches, opposing pairs.

The pieces :mod:`.pinch_search` builds its candidate sets from. A *pinch pair* is two contacts
whose connecting line lies inside both friction cones (each force pushes toward the other
contact), so the pair alone holds any squeeze and the fingers' normal forces balance. Two such
pairs far apart along the part's principal (long) axis give the largest moment arm against the
torques of an offset weight and of the shake, which is what fingertips packed on a thin handle
lack.

Contacts are kept away from the part's ends (``end_margin`` of its length along the long axis)
and from its boundary and sharp edges (``edge_margin`` of the contact spacing), so that a
fingertip placed a little off (the benchmark perturbs each contact by 2 mm) still touches the
same face. The numbers come from :class:`~handlegrasp.synthesis.SynthesisConfig`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from handlegrasp.forceclosure.cones import cross

from .config import SynthesisConfig

if TYPE_CHECKING:
    import trimesh

__all__ = ["principal_axis", "edge_points", "keep_inside", "flatness", "flat_threshold",
           "pinch_pairs", "pair_sets", "grow", "balanced_sets", "opposed"]

_DEFAULT = SynthesisConfig()


def principal_axis(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Area-weighted centre ``(3,)`` and unit long axis ``(3,)`` of ``(m, 3, 3)`` triangles."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    area = 0.5 * np.linalg.norm(cross(b - a, c - a), axis=1)
    cen = triangles.mean(axis=1)
    w = area / max(float(area.sum()), 1e-300)
    mean = w @ cen
    d = cen - mean
    cov = (d * w[:, None]).T @ d
    _, vecs = np.linalg.eigh(cov)
    return mean, vecs[:, -1]


def edge_points(mesh: trimesh.Trimesh, faces: np.ndarray, step: float,
                sharp: bool = True, *, config: SynthesisConfig = _DEFAULT) -> np.ndarray:
    """(k, 3) points every ``step`` along the part's boundary edges and (``sharp``) sharp edges.

    A boundary edge is used by one face of the part only (where it meets the rest of the
    object, or a hole); a sharp edge joins two faces of the part at more than
    ``config.sharp_angle``.
    """
    fset = np.zeros(len(mesh.faces), dtype=bool)
    fset[faces] = True
    sub = np.asarray(mesh.faces)[faces]
    edges = np.sort(np.stack([sub[:, [0, 1]], sub[:, [1, 2]], sub[:, [2, 0]]], 1).reshape(-1, 2),
                    axis=1)
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    segs = [uniq[counts == 1]]
    adj = np.asarray(mesh.face_adjacency)
    if sharp and len(adj):
        both = fset[adj[:, 0]] & fset[adj[:, 1]]
        sharp = both & (np.asarray(mesh.face_adjacency_angles) > config.sharp_angle)
        segs.append(np.sort(np.asarray(mesh.face_adjacency_edges)[sharp], axis=1))
    seg = np.unique(np.vstack(segs), axis=0) if sum(len(s) for s in segs) else np.zeros((0, 2), int)
    if len(seg) == 0:
        return np.zeros((0, 3))
    v = np.asarray(mesh.vertices, dtype=float)
    p0, p1 = v[seg[:, 0]], v[seg[:, 1]]
    n = np.clip(np.ceil(np.linalg.norm(p1 - p0, axis=1) / step).astype(int), 1, 64)
    t = np.concatenate([np.arange(k + 1) / k for k in n])
    i = np.repeat(np.arange(len(seg)), n + 1)
    return p0[i] + t[:, None] * (p1[i] - p0[i])


def keep_inside(points: np.ndarray, axis: np.ndarray, mean: np.ndarray, span: tuple[float, float],
                edges: np.ndarray, margin: float, *,
                config: SynthesisConfig = _DEFAULT) -> np.ndarray:
    """(k,) bool: samples ``config.end_margin`` away from the long axis' ends (``span``, along
    ``axis`` from ``mean``) and ``margin`` from the ``(e, 3)`` ``edges`` points."""
    from scipy.spatial import cKDTree

    t = (points - mean) @ axis
    lo, hi = span
    pad = config.end_margin * (hi - lo)
    ok = (t >= lo + pad) & (t <= hi - pad)
    if len(edges):
        dist, _ = cKDTree(edges).query(points, k=1)
        ok &= dist >= margin
    return ok


def flatness(points: np.ndarray, normals: np.ndarray, cloud: np.ndarray,
             cloud_normals: np.ndarray, radius: float, *,
             config: SynthesisConfig = _DEFAULT) -> np.ndarray:
    """(k,) float: mean ``n . n_c`` over the ``(c, 3)`` surface samples ``cloud`` (unit normals
    ``cloud_normals``, area-weighted) within ``radius`` of each of the ``(k, 3)`` points: 1 on
    a flat patch, lower where the surface curves or folds under a fingertip (it slides off
    there). The mean, not the least: a scanned mesh's face normals are noisy.

    Only samples of the same sheet count: one that faces away (``n . n_c <
    config.other_side``) and lies more than ``config.sheet_depth * radius`` behind the tangent
    plane is the far side of a thin part (a spoon's handle, a wire), which a fingertip on this
    side never touches.

    With a fingertip radius the pinch search asks it of the fingertips' centres instead
    (:func:`.tipnormal.centre_flatness`): how much the normal turns as the fingertip moves."""
    from scipy.spatial import cKDTree

    near = cKDTree(cloud).query_ball_point(points, radius)
    out = np.ones(len(points))
    for i, idx in enumerate(near):
        if idx:
            dots = cloud_normals[idx] @ normals[i]
            depth = (cloud[idx] - points[i]) @ normals[i]
            same = (dots >= config.other_side) | (depth >= -config.sheet_depth * radius)
            if same.any():
                out[i] = min(1.0, float(np.mean(dots[same])))
    return out


def flat_threshold(flat: np.ndarray, *, config: SynthesisConfig = _DEFAULT) -> float:
    """The least flatness a pinch contact needs: ``config.flat_min``, or lower on a part where
    fewer than ``config.min_inside`` of the ``(k,)`` samples ``flat`` reach it (a thin round
    part is curved everywhere under a fingertip): then the flattest ``min_inside`` qualify."""
    least, inside = config.flat_min, config.min_inside
    if not len(flat) or np.mean(flat >= least) >= inside:
        return least
    return float(min(least, np.quantile(flat, 1.0 - inside)))


def pinch_pairs(points: np.ndarray, normals: np.ndarray, tips: np.ndarray, mu: float,
                spacing: float, count: int | None = None, flat: np.ndarray | None = None, *,
                config: SynthesisConfig = _DEFAULT) -> tuple[np.ndarray, np.ndarray]:
    """The best opposing pairs among ``(k, 3)`` samples with unit outward ``(k, 3)`` normals.

    A pair ``(i, j)`` is kept when the line between the points makes an angle with both inward
    normals inside the friction cone (score ``min(-u . n_i, u . n_j) > cos(atan(mu))``, ``u``
    from ``i`` to ``j``) and the fingertips' ``(k, 3)`` centres ``tips`` are ``spacing`` apart;
    the ``count`` (default ``config.pairs``) best scores win, each sample in one pair at most.
    With ``flat`` (``(k,)``, :func:`flatness`), a pair ranks by the least of its score and its
    two flatnesses, and samples at least :func:`flat_threshold` flat only are paired.

    Returns
    -------
    pairs : (p, 2) int
    score : (p,) float
    """
    from scipy.spatial.distance import cdist

    count = config.pairs if count is None else count
    k = len(points)
    dist = np.maximum(cdist(points, points), 1e-300)
    a = points @ normals.T  # a[j, i] = p_j . n_i
    diag = np.diag(a)
    # -u_ij . n_i = -(p_j - p_i) . n_i / d and u_ij . n_j = (p_j - p_i) . n_j / d
    s = np.minimum(diag[:, None] - a.T, diag[None, :] - a) / dist
    s[cdist(tips, tips) < spacing] = -np.inf
    s[np.tril_indices(k)] = -np.inf
    cone = np.cos(np.arctan(mu))
    rank = s
    if flat is not None:
        least = flat_threshold(flat, config=config)
        s[(flat < least)[:, None] | (flat < least)[None, :]] = -np.inf
        rank = np.minimum(s, np.minimum(flat[:, None], flat[None, :]))
    ok = np.flatnonzero(s.ravel() > cone)
    order = ok[np.argsort(-rank.ravel()[ok], kind="stable")]
    used = np.zeros(k, dtype=bool)
    pairs: list[tuple[int, int]] = []
    for f in order:
        i, j = divmod(int(f), k)
        if used[i] or used[j]:
            continue
        used[i] = used[j] = True
        pairs.append((i, j))
        if len(pairs) >= count:
            break
    out = np.asarray(pairs, dtype=int).reshape(-1, 2)
    return out, s[out[:, 0], out[:, 1]] if len(out) else np.zeros(0)


def pair_sets(points: np.ndarray, tips: np.ndarray, pairs: np.ndarray, axis: np.ndarray,
              spacing: float, count: int) -> np.ndarray:
    """(s, 4) int: two-pair sets, fingertip centres ``tips`` ``(k, 3)`` ``spacing`` apart,
    widest along ``axis`` first."""
    if len(pairs) < 2:
        return np.zeros((0, 4), dtype=int)
    a, b = np.triu_indices(len(pairs), k=1)
    quad = np.hstack([pairs[a], pairs[b]])
    tq = tips[quad]  # (s, 4, 3)
    gap = np.linalg.norm(tq[:, :2, None] - tq[:, None, 2:], axis=3).min(axis=(1, 2))
    ok = gap >= spacing
    quad = quad[ok]
    pq = points[quad]
    mid = pq.reshape(-1, 2, 2, 3).mean(axis=2) @ axis  # (s, 2) pair centres along the axis
    arm = np.abs(mid[:, 0] - mid[:, 1])
    return quad[np.argsort(-arm, kind="stable")[:count]]


def grow(tips: np.ndarray, quad: np.ndarray, pairs: np.ndarray, fingers: int,
         spacing: float) -> np.ndarray | None:
    """(fingers,) int: a two-pair set grown by further pairs (then one single sample when
    ``fingers`` is odd), each the one whose fingertip centres (``tips``, ``(k, 3)``) are
    farthest from those chosen; None if none is ``spacing`` clear."""
    chosen = list(quad)
    free = ~np.isin(pairs, chosen).any(axis=1)
    while len(chosen) < fingers:
        near = np.min(np.linalg.norm(tips[:, None] - tips[chosen][None], axis=2), axis=1)
        if fingers - len(chosen) >= 2 and free.any():
            gap = np.where(free, np.minimum(near[pairs[:, 0]], near[pairs[:, 1]]), -np.inf)
            best = int(np.argmax(gap))
            if gap[best] < spacing:
                return None
            chosen += [int(pairs[best, 0]), int(pairs[best, 1])]
            free[best] = False
        else:
            near[chosen] = -np.inf
            best = int(np.argmax(near))
            if near[best] < spacing:
                return None
            chosen.append(best)
    return np.asarray(chosen, dtype=int)


def balanced_sets(points: np.ndarray, normals: np.ndarray, tips: np.ndarray, pairs: np.ndarray,
                  fingers: int, spacing: float, center: np.ndarray, scale: float, count: int,
                  rng: np.random.Generator, draws: int = _DEFAULT.draws) -> np.ndarray:
    """(s, fingers) int: sets of pinch-pair endpoints whose equal normal squeezes balance best.

    ``draws`` random sets of ``fingers`` endpoints (fingertip centres ``spacing`` apart) are
    ranked by the norm of the net wrench of unit normal forces (moments about ``center`` over
    ``scale``): the two-pinch sets come out balanced, and so do staggered ones (two fingers on
    one side of the part, two on the other between them), which spread the contacts over more
    than two places along a curved handle.
    """
    ends = np.unique(pairs.ravel())
    if len(ends) < fingers:
        return np.zeros((0, fingers), dtype=int)
    idx = np.sort(ends[rng.integers(len(ends), size=(draws, fingers))], axis=1)
    idx = np.unique(idx, axis=0)
    tq = tips[idx]
    gap = np.linalg.norm(tq[:, :, None] - tq[:, None], axis=3)
    gap[:, np.arange(fingers), np.arange(fingers)] = np.inf
    idx = idx[gap.min(axis=(1, 2)) >= spacing]
    f = -normals[idx]
    net = np.hstack([f.sum(axis=1), cross((points[idx] - center) / scale, f).sum(axis=1)])
    return idx[np.argsort(np.linalg.norm(net, axis=1), kind="stable")[:count]]


def opposed(points: np.ndarray, normals: np.ndarray, friction: float) -> bool:
    """Whether every contact of a set is one end of a pinch: for each of the ``(n, 3)`` points
    with unit outward ``(n, 3)`` normals, another whose connecting line lies within
    ``atan(friction)`` of both inward normals (with ``friction = mu``: inside both friction
    cones, the rule :func:`pinch_pairs` pairs samples by).

    Two fingers whose line lies inside both cones squeeze each other along it, friction taking
    the part of each force across the normal, so a set of such pinches balances every squeeze
    where it acts. A staggered set (fingers on alternate sides at different places along the
    part, as :func:`balanced_sets` also proposes) balances its squeezes only through the part:
    its balance holds for the planned normals and breaks when the hand is placed a little off.
    """
    points, normals = np.asarray(points, dtype=float), np.asarray(normals, dtype=float)
    if len(points) < 2:
        return False
    d = points[None, :] - points[:, None]  # d[i, j] = p_j - p_i
    length = np.linalg.norm(d, axis=2)
    np.fill_diagonal(length, np.inf)
    u = d / np.maximum(length, 1e-300)[..., None]
    # the cosines of the line i -> j with i's inward normal and with j's (outward along u)
    at_i = -np.einsum("ijk,ik->ij", u, normals)
    at_j = np.einsum("ijk,jk->ij", u, normals)
    inside = np.minimum(at_i, at_j) > np.cos(np.arctan(friction))
    return bool((inside & np.isfinite(length)).any(axis=1).all())
