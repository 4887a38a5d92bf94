"""The paper's sufficient force-closure condition (El-Khoury & Sahbani, section V.A).

Proposition 3. Let ``B = [b_1 .. b_6]`` be six linearly independent primitive wrenches of the
first ``n - 1`` contacts and ``gamma`` a wrench of the n-th contact's friction cone. If
``beta = B^-1 gamma < 0`` (every entry strictly negative) the grasp is force-closure.

Why (soundness): ``gamma - sum_i beta_i b_i = 0`` with all seven coefficients ``1, -beta_i``
strictly positive, and ``B`` spans ``R^6``. Any wrench ``x = B a`` is then
``x = B (a - s beta) + s gamma`` with ``s`` large enough that ``a - s beta > 0``: a positive
combination of primitive wrenches. So the wrenches positively span ``R^6``. ``gamma`` may be any
positive combination ``C w`` (``w >= 0``) of the n-th cone's edge wrenches ``C``, since the cone
of forces is convex and ``f -> wrench`` is linear; the test below tries a fixed set of such
combinations. Nothing else is assumed, so every ``True`` carries a checkable certificate.

Choosing the bases (recall). Write ``K = pos(W')`` for the cone of the ``n - 1`` contacts'
wrenches. The grasp is force-closure exactly when ``K`` is full-dimensional and some ``gamma``
of the n-th cone has ``-gamma`` in the interior of ``K`` (if ``K + pos(C) = R^6`` but no such
``gamma`` existed, a hyperplane would separate ``int K`` from ``-pos(C)`` and both cones would lie
in one closed half-space). ``K`` is the union of the simplicial cones ``pos(B)`` of its bases
(Caratheodory), and ``-gamma`` lies inside ``pos(B)`` exactly when ``B^-1 gamma < 0``. So the
useful basis is the one whose simplicial cone contains ``-gamma``, and we *find* it instead of
enumerating bases: non-negative least squares ``min |W' l + gamma|, l >= 0`` (Lawson-Hanson
active set) ends with at most six positive weights, the columns of a simplicial cone containing
``-gamma`` when the residual is zero. When the residual is not zero, the residual ``y`` is a
Farkas certificate: ``y . w <= 0`` for every wrench of ``K`` (the optimality conditions of NNLS),
so if also ``y . c <= 0`` for every edge ``c`` of the n-th cone all wrenches lie in one closed
half-space and the grasp is certainly *not* force-closure: that ends the search early and
exactly, and a residual that does not reject points at the edge of the n-th cone most likely
to close (the largest ``y . c``), which becomes the next target.
"""

from __future__ import annotations

import functools

import numpy as np

from .cones import check_contacts, check_edges, check_mu
from .wrenches import edge_wrenches, reference

__all__ = ["CERT_TOL", "NNLS_TOL", "FARKAS_TOL", "certify", "certify_bounded", "inverse_bounds",
           "is_force_closure_sufficient", "target_basis", "gamma_weights"]

#: ``beta = B^-1 gamma`` counts as strictly negative when ``max(beta) < -CERT_TOL * max|beta|``
#: even after adding a bound on its round-off error (see :func:`certify`).
CERT_TOL = 1e-9

#: NNLS residual (relative to the target's norm) below which the target is inside ``pos(W')``.
NNLS_TOL = 1e-9

#: a unit Farkas direction ``y`` proves non-closure when ``y . w <= FARKAS_TOL`` for every
#: primitive wrench ``w`` (unit-size). NNLS makes ``y . w`` exactly 0 on the columns it used,
#: up to round-off ~1e-16, so the bound must be a little positive; a grasp rejected by it is at
#: most 1e-10 away from not being force-closure. Rejection only ends the search: it can cost
#: recall on such knife-edge grasps, never soundness.
FARKAS_TOL = 1e-10


@functools.lru_cache(maxsize=16)
def gamma_weights(edges: int) -> np.ndarray:
    """The positive combinations of a cone's edges tried as ``gamma``.

    Column 0 is the axis (the mean edge); then the edges, the midpoints of adjacent edges (on
    the pyramid's faces), for fewer than 12 edges also the quarter points between adjacent
    edges, the edges and midpoints pulled half-way toward the axis, and points on the chords
    between non-adjacent edges (midpoints; below 12 edges also the thirds).

    Parameters
    ----------
    edges : int

    Returns
    -------
    (edges, g) float, read-only
        Non-negative columns, each summing to 1; ``g = 109`` for 8 edges, ``169`` for 16.
    """
    e = check_edges(edges)
    eye = np.eye(e)
    nxt = np.roll(eye, 1, axis=1)
    mids = (eye + nxt) / 2.0
    axis = np.full((e, 1), 1.0 / e)
    parts = [axis, eye, mids]
    if e < 12:
        parts += [0.75 * eye + 0.25 * nxt, 0.25 * eye + 0.75 * nxt]
    parts += [0.5 * eye + 0.5 * axis, 0.5 * mids + 0.5 * axis]
    # chords between non-adjacent edges: forces well off the axis but inside the cone, where
    # the closing forces of knife-edge grasps often are (thirds too below 12 edges)
    i, j = np.triu_indices(e, k=2)
    keep = (j - i) != e - 1  # edge 0 and edge e-1 are adjacent
    i, j = i[keep], j[keep]
    splits = (0.5,) if e >= 12 else (1 / 3, 0.5, 2 / 3)
    for t in splits:
        chord = np.zeros((e, len(i)))
        chord[i, np.arange(len(i))] = t
        chord[j, np.arange(len(i))] = 1.0 - t
        parts.append(chord)
    out = np.hstack(parts)
    out.flags.writeable = False
    return out


def _strictly_negative(beta: np.ndarray, axis: int) -> np.ndarray:
    """``max(beta) < -CERT_TOL * max|beta|`` along ``axis``."""
    return np.max(beta, axis=axis) < -CERT_TOL * np.max(np.abs(beta), axis=axis)


def certify(basis: np.ndarray, gammas: np.ndarray,
            inverse: np.ndarray | None = None) -> np.ndarray:
    """Check Proposition 3 certificates with an a-posteriori error bound.

    Parameters
    ----------
    basis : (r, 6, 6) float
        Columns are primitive wrenches of the ``n - 1`` contacts.
    gammas : (r, 6, g) float
        Wrenches of the n-th cone (positive combinations of its edge wrenches).
    inverse : (r, 6, 6) float or None
        Approximate inverses ``X`` of the bases (e.g. kept up to date by rank-one pivots);
        None computes them. Any ``X`` will do: its quality enters the bound.

    Returns
    -------
    (r,) bool
        True where some ``beta = X gamma`` is certainly strictly negative:
        ``max(beta) + err < -CERT_TOL * max|beta|`` with
        ``err = |X|_F / (1 - |I - X B|_F) * |B beta - gamma|_2 + 1e-12 |beta|``, a bound on
        ``|B^-1 gamma - beta|`` (``B^-1 (gamma - B beta)``, and
        ``|B^-1| <= |X| / (1 - |I - X B|)``), so neither round-off nor a drifted inverse can
        fake a certificate. A singular basis certifies nothing.
    """
    r = len(basis)
    out = np.zeros(r, dtype=bool)
    if r == 0:
        return out
    if inverse is None:
        try:
            inverse = np.linalg.inv(basis)
        except np.linalg.LinAlgError:  # some basis exactly singular: certify the others
            if r == 1:
                return out
            for i in range(r):
                out[i] = bool(certify(basis[i:i + 1], gammas[i:i + 1])[0])
            return out
        fresh = True
    else:
        fresh = False
    good, bound = inverse_bounds(basis, inverse)
    if not fresh and not np.all(good):  # a drifted inverse: start those again from LAPACK
        redo = np.flatnonzero(~good)
        out[redo] = certify(basis[redo], gammas[redo])
    ok = certify_bounded(basis, gammas, inverse, bound)
    out[good] = ok[good]
    return out


def inverse_bounds(basis: np.ndarray, inverse: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per basis, whether its approximate inverse is usable and the bound on ``|B^-1|``.

    Parameters
    ----------
    basis, inverse : (r, 6, 6) float
        Bases ``B`` and approximate inverses ``X``.

    Returns
    -------
    good : (r,) bool
        ``|I - X B|_F < 0.5`` (False for NaN): only then does the bound hold.
    bound : (r,) float
        ``|X|_F / max(1 - |I - X B|_F, 0.5) >= |B^-1|_2`` where ``good``.
    """
    drift = np.linalg.norm(np.eye(6) - inverse @ basis, axis=(1, 2))  # (r,)
    good = drift < 0.5  # also False for NaN
    bound = np.linalg.norm(inverse, axis=(1, 2)) / np.maximum(1.0 - drift, 0.5)
    return good, bound


def certify_bounded(basis: np.ndarray, gammas: np.ndarray, inverse: np.ndarray,
                    bound: np.ndarray) -> np.ndarray:
    """The check of :func:`certify` given :func:`inverse_bounds`' ``bound`` (only valid where
    ``good``; the caller must drop the others).

    Parameters
    ----------
    basis, inverse : (r, 6, 6) float
    gammas : (r, 6, g) float
    bound : (r,) float

    Returns
    -------
    (r,) bool
        Some ``beta = X gamma`` has ``max(beta) + err < -CERT_TOL * max|beta|``, ``err`` the
        bound of :func:`certify` on ``|B^-1 gamma - beta|``.
    """
    with np.errstate(invalid="ignore", over="ignore"):
        beta = inverse @ gammas  # (r, 6, g)
        resid = np.linalg.norm(basis @ beta - gammas, axis=1)  # (r, g)
        size = np.max(np.abs(beta), axis=1)  # (r, g)
        err = bound[:, None] * resid + 1e-12 * size
        return np.any(np.max(beta, axis=1) + err < -CERT_TOL * size, axis=1)


def _complete_basis(wp: np.ndarray, idx: np.ndarray) -> np.ndarray | None:
    """Add columns of ``wp`` (6, m) to the independent columns ``idx`` until there are 6."""
    from scipy.linalg import qr

    if len(idx) >= 6:
        return idx[:6] if len(idx) == 6 else None
    q, _ = np.linalg.qr(wp[:, idx]) if len(idx) else (np.zeros((6, 0)), None)
    rest = np.setdiff1d(np.arange(wp.shape[1]), idx)
    resid = wp[:, rest] - q @ (q.T @ wp[:, rest])
    _, _, piv = qr(resid, pivoting=True, mode="economic")
    return np.concatenate([idx, rest[piv[: 6 - len(idx)]]])


def target_basis(wp: np.ndarray, d: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The basis whose simplicial cone holds ``d``, or a Farkas direction.

    Parameters
    ----------
    wp : (6, m) float
        Wrenches of the ``n - 1`` contacts, as columns.
    d : (6,) float
        Target, ``-gamma``.

    Returns
    -------
    idx : (6,) int or None
        Six independent columns of ``wp`` whose cone contains ``d`` (when NNLS reached it).
    y : (6,) float or None
        When ``d`` is outside ``pos(wp)``: unit ``y`` with ``y . w <= 0`` on ``pos(wp)`` and
        ``y . d > 0``.
    """
    from scipy.optimize import nnls

    lam, res = nnls(wp, d)
    if res > NNLS_TOL * np.linalg.norm(d):
        y = d - wp @ lam
        return None, y / np.linalg.norm(y)
    idx = _complete_basis(wp, np.flatnonzero(lam > 0))
    if idx is None:
        return None, None
    return idx, None


def is_force_closure_sufficient(points: object, normals: object, mu: float, *, edges: int = 8,
                                center: object = None, scale: float | None = None) -> bool:
    """The paper's sufficient test on one grasp, every contact tried as the n-th.

    For each contact ``k`` the other contacts' wrenches ``W'`` form ``pos(W')``; targets
    ``-gamma`` are first the axis wrench of contact ``k`` (all ``k``), then, for the contacts
    still open, the edge of contact ``k`` the last Farkas direction rated most promising, then
    every edge. Each target gives a basis by NNLS and the fixed combinations of
    :func:`gamma_weights` are tested against it (Proposition 3). ``True`` only with a
    certificate; ``False`` either with a Farkas certificate of non-closure or when no basis
    certified the grasp.

    Parameters
    ----------
    points : (n, 3) float
    normals : (n, 3) float, outward
    mu : float, > 0
    edges : int
    center, scale
        Moment reference and characteristic length (:func:`~.wrenches.reference`); the answer
        does not depend on them.

    Returns
    -------
    bool
    """
    p, nrm = check_contacts(points, normals)
    mu = check_mu(mu)
    edges = check_edges(edges)
    n = len(p)
    if n < 2:
        return False
    c, length = reference(p, center, scale)
    w = edge_wrenches(p, nrm, mu, edges, c, length).transpose(0, 2, 1)  # (n, 6, e)
    w_all = w.transpose(1, 0, 2).reshape(6, -1)
    weights = gamma_weights(edges)
    # each contact's queue of targets -gamma, tried breadth-first over the contacts:
    # the axis first; then the edge the Farkas direction rates best; then every edge.
    queues = [[-w[k].mean(axis=1)] for k in range(n)]
    others: dict[int, np.ndarray] = {}
    for step in range(edges + 2):
        for k in range(n):
            if step >= len(queues[k]):
                continue
            if k not in others:
                others[k] = np.delete(w, k, axis=0).transpose(1, 0, 2).reshape(6, -1)
            basis, y = target_basis(others[k], queues[k][step])
            if basis is not None:
                if certify(others[k][None, :, basis], (w[k] @ weights)[None])[0]:
                    return True
            elif y is not None:
                if np.max(y @ w_all) <= FARKAS_TOL:
                    return False  # every wrench in the half-space y . x <= 0: not closure
            if step == 0:
                rest = [-w[k][:, j] for j in range(edges)]
                if y is not None:  # the most promising edge first
                    best = int(np.argmax(y @ w[k]))
                    rest.insert(0, rest.pop(best))
                queues[k].extend(rest)
    return False

