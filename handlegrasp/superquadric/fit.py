"""Recovery of a deformable superquadric from surface points (paper III.C.2).

Least squares over all 15 parameters by Levenberg-Marquardt (Solina & Bajcsy 1990) with an
analytic, vectorised Jacobian (:mod:`residual`) and a batched, bounded LM (:mod:`lm`):

1. Normalise: centre on the centroid, scale by the RMS radius.
2. Multi-start: the local z axis (tapering and bending act along z) along each principal axis
   of the points' moments and of their estimated normals (:mod:`axes`; the normals' axes do
   not turn when one side of the part is unseen, the moments' do), times a few (e1, e2)
   seeds; sizes from the spread of the points about a parabola fitted to their mid-line,
   whose curvature seeds the bend; and tubes along the circular arc of the points'
   centreline in each principal plane (:mod:`arc`; handles bend beyond a parabola's reach,
   and a wall cut from a cup is a thin bent slab). All starts iterate together on a small
   subsample for a few steps; the cheapest survive each stage (``FitConfig.stages``), with
   the cheapest arc of each plane whatever its rank.
3. Choose among the survivors by a two-way distance (:mod:`select`): the one-way cost alone
   prefers a blob tapered to a dome through an open U- or C-shaped tube's points (a mug
   handle cut from its cup), or a fat blob through a wall's, while most of the blob's
   surface is far from every point. The straight starts' survivors are the cheapest by the
   radial cost, so those fat blobs are not favoured (no margin for the cheapest).
4. Refine the best few on a larger subsample (``FitConfig.refine_points``) and choose again
   by the two-way distance. The arcs (in 2.) and the refinement use the radial distance times
   the cosine between the ray and the surface normal (``"normal"``, :mod:`residual`): the
   radial distance to a thin part's face meets it at a grazing angle and is many times the
   distance to it, so the radial cost's optimum through a thin part's points is a fat blob.

Accuracy is measured on all points and on the true surface by ``benchmarks/superquadric.py``.
The residual is the radial distance with a soft-L1 loss (:mod:`residual`), chosen over the
paper's Solina cost by that benchmark: it fits more accurately under noise and outliers, with
plain L2 or the same soft-L1 loss on Solina's cost (the numbers are in CHANGELOG.md). Solina's
residual ``F**e1 - 1`` grows with the power of F, not with distance, so points are weighted by
where they sit along their ray and by the exponent: noise and outliers pull the fit unevenly.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from handlegrasp.errors import FitError, choices
from handlegrasp.superquadric.arc import arc_start
from handlegrasp.superquadric.axes import normal_axes, principal_axes
from handlegrasp.superquadric.lm import Candidates, levenberg_marquardt, project
from handlegrasp.superquadric.model import Superquadric
from handlegrasp.superquadric.residual import COSTS, residuals
from handlegrasp.superquadric.rotation import matrix_to_euler_zyz
from handlegrasp.superquadric.select import two_way

__all__ = [
    "FitConfig",
    "FitResult",
    "fit",
    "fit_with_info",
    "MIN_POINTS",
    "BEND_SEEDS",
    "AXIS_SOURCES",
    "SELECTIONS",
]

MIN_POINTS = 20
_SIZE_BOUNDS = (1e-3, 20.0)  # sizes in units of the points' RMS radius
_START_POINTS = 500  # points used for the moment and mid-line estimates of the starts
AXIS_SOURCES = ("both", "moments", "normals")
BEND_SEEDS = ("parabola", "straight", "flip")
SELECTIONS = ("two-way", "cost")
# The arc starts' principal planes (the arc's plane, then the axis across it): a handle's tube
# bends in the plane of its two largest axes, a wall cut from a cup (a thin bent slab) in the
# plane of its chord and its thickness, whichever of its height and its chord is the longer.
ARC_PLANES = ((0, 1, 2), (0, 2, 1), (1, 2, 0))


@dataclass(frozen=True)
class FitConfig:
    """Settings of :func:`fit` (the benchmark records them next to its numbers).

    Attributes
    ----------
    cost : residual of the multi-start's straight starts: ``"radial"`` (default),
        ``"normal"`` (see ``refine_cost``) or ``"solina"`` (the paper's)
    robust : soft-L1 scale as a fraction of the points' RMS radius; None for plain L2
    e_seeds : (e1, e2) starting exponents, each tried with every axis choice
    axis_choices : which principal axes (0 = largest variance) to try as the local z axis
    axes : principal axes of the points' ``"moments"``, of their estimated ``"normals"``
        (robust to an unseen side), or ``"both"`` (twice the starts)
    arc : also start along a circular arc, per principal plane (:data:`ARC_PLANES`: a
        handle's tube, a wall cut from a cup) and e seed
    bend_seeds : per start, ``"parabola"`` (mid-line curvature), ``"straight"``, ``"flip"``
    stages : (points, LM iterations, straight starts kept) of each multi-start stage; with
        more than one kept, the cheapest arc start of each plane is kept too, whatever its
        rank
    arc_planes : the principal planes of the arc starts (default :data:`ARC_PLANES`)
    arc_cost : residual of the arc starts in the multi-start (None: ``cost``); ``"normal"``
        (default, see ``refine_cost``) keeps a thin bent slab thin
    refine_keep : how many of the last stage's survivors are refined, the best by
        ``select`` (then the best of them by ``select`` after the refinement)
    select : how the refined candidates are chosen: ``"two-way"`` (default; the two-way
        Chamfer distance of :mod:`select`, so a surface far from every point loses) or
        ``"cost"`` (the fit's own one-way cost)
    select_margin : with ``"two-way"``, another candidate replaces the cheapest straight start
        only when its distance is below this fraction of that one's (1: none; the radial cost
        that ranks them prefers fat blobs through thin parts; a single view's fit keeps 0.8,
        :data:`handlegrasp.superquadric.parts.VIEW_FIT`)
    select_points : points of the two-way comparison
    refine_points : points of the final refinement (None: all)
    refine_iter : LM iterations of the refinement
    refine_cost : residual of the refinement (None: ``cost``); ``"normal"`` (default) is the
        radial distance times the cosine between the ray and the surface normal, the
        first-order distance to the surface: the radial distance of a point on a thin part
        (a wall cut from a cup: a thin bent slab) meets its face at a grazing angle and is many
        times its distance, so the radial optimum is a fat blob through the points. The
        straight starts keep the radial cost: its global pull on the shape recovers partly
        unseen parts better (benchmarks/superquadric.py, "missing 30%")
    ftol : a start stops when an accepted step lowers its cost by less than this fraction
    """

    cost: str = "radial"
    robust: float | None = 0.02
    e_seeds: tuple[tuple[float, float], ...] = ((0.5, 0.5), (1.0, 1.0), (0.2, 0.2))
    axis_choices: tuple[int, ...] = (0, 1, 2)
    bend_seeds: tuple[str, ...] = ("parabola",)
    stages: tuple[tuple[int, int, int], ...] = ((128, 5, 2),)
    refine_keep: int = 1
    select: str = "two-way"
    select_points: int = 300
    refine_points: int | None = 600
    refine_iter: int = 15
    ftol: float = 1e-4
    axes: str = "both"
    arc: bool = True
    refine_cost: str | None = "normal"
    arc_cost: str | None = "normal"
    arc_planes: tuple[tuple[int, int, int], ...] = ARC_PLANES
    select_margin: float = 1.0

    def __post_init__(self) -> None:
        if self.cost not in COSTS:
            raise FitError(f"cost must be {choices(COSTS)}, got {self.cost!r}")
        for name in ("refine_cost", "arc_cost"):
            if getattr(self, name) not in (*COSTS, None):
                raise FitError(f"{name} must be {choices(COSTS)} or None, got "
                               f"{getattr(self, name)!r}")
        unknown = sorted(set(self.bend_seeds) - set(BEND_SEEDS))
        if unknown or not self.bend_seeds:
            raise FitError(f"bend_seeds must be some of {choices(BEND_SEEDS)}, got {unknown}")
        if self.axes not in AXIS_SOURCES:
            raise FitError(f"axes must be {choices(AXIS_SOURCES)}, got {self.axes!r}")
        if self.select not in SELECTIONS:
            raise FitError(f"select must be {choices(SELECTIONS)}, got {self.select!r}")
        if not 0.0 < self.select_margin <= 1.0:
            raise FitError(f"select_margin must be in (0, 1], got {self.select_margin}")
        if self.refine_keep < 1:
            raise FitError(f"refine_keep must be >= 1, got {self.refine_keep}")
        if not self.e_seeds or not self.axis_choices or not set(self.axis_choices) <= {0, 1, 2}:
            raise FitError("e_seeds must be non-empty and axis_choices some of 0, 1, 2")
        bad = [p for p in self.arc_planes if sorted(p) != [0, 1, 2]]
        if bad or not self.arc_planes:
            raise FitError(f"arc_planes must be orderings of the axes (0, 1, 2), e.g. "
                           f"{ARC_PLANES}, got {self.arc_planes!r}")


@dataclass(frozen=True)
class FitResult:
    """A fitted superquadric with diagnostics."""

    superquadric: Superquadric
    rms: float  # RMS final residual on all points: the points' units, or Solina's
    start: int  # index of the winning start (axis choice major, then e seed, then bend seed)
    iterations: int  # LM iterations of the refinement
    seconds: float  # wall time of the whole fit
    config: FitConfig = field(repr=False)


def _finite_rows(values: object, name: str) -> np.ndarray:
    """``values`` as a finite (n, 3) float array, or FitError naming them ``name``."""
    try:
        p = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise FitError(f"{name} must be an (n, 3) array of numbers: {exc}") from None
    if p.ndim != 2 or p.shape[1] != 3:
        raise FitError(f"{name} must have shape (n, 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise FitError(f"{name} must be finite; {int(np.sum(~np.isfinite(p).all(1)))} are not")
    return p


def _check_points(points: object) -> np.ndarray:
    p = _finite_rows(points, "points")
    if len(p) < MIN_POINTS:
        raise FitError(f"need at least {MIN_POINTS} points to fit a superquadric, got {len(p)}")
    return p


def _check_free(free: object) -> np.ndarray | None:
    return None if free is None else _finite_rows(free, "free points")


def _subsample(p: np.ndarray, n: int | None, gen: np.random.Generator) -> np.ndarray:
    """At most ``n`` of the (m, 3) points, drawn without replacement (all if n is None)."""
    if n is None or len(p) <= n:
        return p
    return p[gen.choice(len(p), n, replace=False)]


def _starts(p: np.ndarray, axes: np.ndarray, config: FitConfig) -> tuple[Candidates, np.ndarray]:
    """Initial candidates: axis choice x e seed x bend seed, sizes and bend from the points;
    then the arc starts (:mod:`arc`), per principal plane (:data:`ARC_PLANES`) x e seed.

    For each choice of local frame, the points' mid-line ``x(z), y(z) ~ c0 + c1 z + c2 z^2``
    is fitted by least squares (bending ``(u, v) ~ 2 c2``, as ``X = u z^2/2 + ...``); the
    sizes are half the 1-99 percentile spread about it.

    Returns
    -------
    candidates : Candidates, S of them
    family : (S,) int -- -1 for the straight starts, the index into ARC_PLANES for the arcs
    """
    sets = []
    if config.axes in ("both", "moments"):
        sets.append(axes)
    if config.axes in ("both", "normals"):
        sets.append(normal_axes(p))
    rots = []
    for frame, zi in [(f, z) for f in sets for z in config.axis_choices]:
        rot = frame[:, [i for i in range(3) if i != zi] + [zi]].copy()
        if np.linalg.det(rot) < 0:
            rot[:, 0] *= -1.0
        rots.append(rot)
    rot = np.array(rots)  # (A, 3, 3)
    q = np.einsum("ni,aij->anj", p, rot)
    z = q[:, :, 2]
    basis = np.stack([np.ones_like(z), z, z * z], axis=2)
    coef = np.linalg.solve(
        np.einsum("ani,anj->aij", basis, basis) + 1e-12 * np.eye(3),
        np.einsum("ani,anj->aij", basis, q[:, :, :2]),
    )  # (A, 3, 2): rows c0, c1, c2
    straight = q.copy()
    straight[:, :, :2] -= (z * z)[:, :, None] * coef[:, None, 2] + coef[:, None, 0]
    ordered = np.sort(straight, axis=1)
    lo, hi = ordered[:, int(0.01 * (len(p) - 1))], ordered[:, int(np.ceil(0.99 * (len(p) - 1)))]
    centre = np.concatenate([coef[:, 0], 0.5 * (lo[:, 2:] + hi[:, 2:])], axis=1)
    size = np.maximum(0.5 * (hi - lo), 1e-3)
    bends = {"parabola": 2.0 * coef[:, 2], "straight": 0.0 * coef[:, 2], "flip": -2.0 * coef[:, 2]}
    shapes, idx = [], []  # the arc's starts come last
    for ai in range(len(rot)):
        for e1, e2 in config.e_seeds:
            for b in config.bend_seeds:
                shapes.append([*size[ai], e1, e2, 0.0, 0.0, *bends[b][ai]])
                idx.append(ai)
    rots, trans = list(rot[np.array(idx)]), list(np.einsum("aij,aj->ai", rot, centre)[idx])
    family = [-1] * len(shapes)
    for fam, plane in enumerate(config.arc_planes if config.arc else ()):
        arc = arc_start(p, axes, plane)
        if arc is None:
            continue
        for e1, e2 in config.e_seeds:
            shapes.append(np.r_[arc[2][:3], e1, e2, arc[2][5:]])
            rots.append(arc[0])
            trans.append(arc[1])
            family.append(fam)
    cands = Candidates(project(np.array(shapes), _SIZE_BOUNDS), np.array(rots), np.array(trans))
    return cands, np.array(family, dtype=int)


def _survivors(costs: np.ndarray, family: np.ndarray, keep: int) -> np.ndarray:
    """Indices of the ``keep`` cheapest straight starts (``family < 0``), best first, then
    (``keep > 1``) the cheapest start of each arc plane (``family >= 0``).

    An arc's one-way cost can be the higher while it is the better model (see :mod:`select`),
    the arcs of the three planes model different parts (a handle's tube, a wall cut from a
    cup: a thin bent slab), and their cost (``FitConfig.arc_cost``) need not be the straight
    starts' one, so the best of each is compared by the two-way distance.

    Parameters
    ----------
    costs : (S,) float (non-finite: never chosen first)
    family : (S,) int -- -1 for the straight starts, the arc's plane (ARC_PLANES) for the arcs
    keep : how many of the cheapest straight starts are kept

    Returns
    -------
    (k,) int, k <= keep + len(ARC_PLANES)
    """
    order = np.argsort(np.where(np.isfinite(costs), costs, np.inf), kind="stable")
    chosen = list(order[family[order] < 0][:keep])
    if keep > 1:
        for fam in np.unique(family[family >= 0]):
            chosen.append(order[family[order] == fam][0])
    return np.array(chosen, dtype=int)


def _choose(cands: Candidates, start_ids: np.ndarray, points: np.ndarray, config: FitConfig,
            keep: int) -> tuple[Candidates, np.ndarray]:
    """The ``keep`` best of the candidates (in their order, best by cost first) by
    ``config.select``: their two-way distance to ``points`` (n, 3) (the first one's favoured
    by ``config.select_margin``), or their order."""
    if len(start_ids) <= keep:
        return cands, start_ids
    if config.select == "two-way":
        score = two_way(cands.shape, cands.rot, cands.trans, points[: config.select_points])
        score[1:] /= config.select_margin  # the cheapest stands unless beaten by this factor
        order = np.argsort(np.where(np.isfinite(score), score, np.inf), kind="stable")[:keep]
    else:
        order = np.arange(keep)
    return cands.take(order), start_ids[order]


def _to_superquadric(c: Candidates, i: int, centre: np.ndarray, scale: float) -> Superquadric:
    a1, a2, a3, e1, e2, kx, ky, u, v = c.shape[i]
    rot = c.rot[i]
    u_, s_, vt = np.linalg.svd(rot)  # re-orthonormalise after many small updates
    rot = u_ @ vt
    return Superquadric.from_parts(
        size=(a1 * scale, a2 * scale, a3 * scale),
        shape=(e1, e2),
        taper=(kx, ky),
        bend=(np.hypot(u, v) / scale, float(np.arctan2(v, u))),
        rotation=np.array(matrix_to_euler_zyz(rot)),
        position=centre + scale * c.trans[i],
    )


def fit_with_info(
    points: np.ndarray,
    *,
    rng: np.random.Generator | int | None = None,
    config: FitConfig | None = None,
    free: np.ndarray | None = None,
) -> FitResult:
    """Fit a superquadric to surface points and report how it went.

    Parameters
    ----------
    points : (n, 3) float
        n >= MIN_POINTS, spread in 3-D (not coplanar, not collinear).
    rng : generator or seed for the subsamples; None means seed 0. The fit is deterministic
        given it and moves with the points under a rigid motion.
    config : FitConfig or None for the defaults
    free : (m, 3) float or None
        Points known to lie outside the object (what a camera saw empty): every candidate
        that holds one inside pays its radial residual (:func:`.lm.levenberg_marquardt`).

    Returns
    -------
    FitResult

    Raises
    ------
    FitError
        Too few points, non-finite values, coplanar or collinear points; free points that are
        not a finite (m, 3) array.
    """
    t0 = time.perf_counter()
    cfg = config or FitConfig()
    p = _check_points(points)
    free_points = _check_free(free)
    gen = np.random.default_rng(0 if rng is None else rng)
    centre, scale, axes = principal_axes(p)
    pn = (p - centre) / scale
    lm_opts = {"cost": cfg.cost, "f_scale": cfg.robust, "size_bounds": _SIZE_BOUNDS,
               "ftol": cfg.ftol,
               "free": None if free_points is None else (free_points - centre) / scale}

    cands, family = _starts(_subsample(pn, _START_POINTS, gen), axes, cfg)
    start_ids = np.arange(len(cands.shape))
    costs = np.zeros(len(start_ids))
    arc_cost, final_cost = cfg.arc_cost or cfg.cost, cfg.refine_cost or cfg.cost
    for n_pts, n_iter, keep in cfg.stages:
        sub = _subsample(pn, n_pts, gen)
        if arc_cost == cfg.cost:
            cands, costs, _ = levenberg_marquardt(cands, sub, max_iter=n_iter, **lm_opts)
        elif (cfg.cost, arc_cost) == ("radial", "normal"):  # one batch
            cands, costs, _ = levenberg_marquardt(cands, sub, max_iter=n_iter, **lm_opts,
                                                  normal=family[start_ids] >= 0)
        else:
            costs = np.empty(len(start_ids))
            is_arc = family[start_ids] >= 0
            for group, name in ((~is_arc, cfg.cost), (is_arc, arc_cost)):
                idx = np.flatnonzero(group)
                if idx.size:
                    out, costs[idx], _ = levenberg_marquardt(
                        cands.take(idx), sub, max_iter=n_iter, **{**lm_opts, "cost": name})
                    cands.put(idx, out)
        order = _survivors(costs, family[start_ids], max(int(keep), 1))
        cands, start_ids, costs = cands.take(order), start_ids[order], costs[order]
    refine = _subsample(pn, cfg.refine_points, gen)
    cands, start_ids = _choose(cands, start_ids, refine, cfg, cfg.refine_keep)
    top, costs, iters = levenberg_marquardt(
        cands, refine, max_iter=cfg.refine_iter, **{**lm_opts, "cost": final_cost}
    )  # fmt: skip
    if len(costs) > 1:
        pick = (_choose(top, start_ids, refine, cfg, 1)[1] if cfg.select == "two-way"
                else start_ids[[int(np.argmin(np.where(np.isfinite(costs), costs, np.inf)))]])
        best = np.flatnonzero(start_ids == pick[0])[:1]
        top, iters, start_ids = top.take(best), iters[best], start_ids[best]
    r, _ = residuals(top.shape, top.rot, top.trans, pn, cost=final_cost, jacobian=False)
    if not (np.all(np.isfinite(top.shape)) and np.all(np.isfinite(top.trans))):
        raise FitError("the fit did not converge to finite parameters (points too degenerate?)")
    rms = float(np.sqrt(np.mean(r * r))) * (scale if final_cost != "solina" else 1.0)
    sq = _to_superquadric(top, 0, centre, scale)
    return FitResult(sq, rms, int(start_ids[0]), int(iters[0]), time.perf_counter() - t0, cfg)


def fit(
    points: np.ndarray,
    *,
    rng: np.random.Generator | int | None = None,
    config: FitConfig | None = None,
    free: np.ndarray | None = None,
) -> Superquadric:
    """Fit a deformable superquadric (15 parameters) to surface points.

    Parameters
    ----------
    points : (n, 3) float
        Points on (or near) the part's surface, n >= 20, spread in 3-D.
    rng : generator or seed for the subsamples (None: seed 0); deterministic given it
    config : FitConfig, optional (the defaults are what the benchmark measures)
    free : (m, 3) float or None -- points known to lie outside the object (see
        :func:`fit_with_info`)

    Returns
    -------
    Superquadric

    Raises
    ------
    FitError
        With the reason: too few points, non-finite input, coplanar or collinear points.
    """
    return fit_with_info(points, rng=rng, config=config, free=free).superquadric
