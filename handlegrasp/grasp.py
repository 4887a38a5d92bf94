"""The grasp value: n contacts with outward unit normals, validated once where it is made.

Every boundary that takes contacts and normals (the force-closure tests, ``GraspPlan``, the
bench's ``PlannedGrasp``, the harness's ``check_grasp``) validates them with
:func:`check_contacts`, raising its own member of the :class:`~handlegrasp.errors.InputError`
family; a :class:`Grasp` has passed it.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from handlegrasp.errors import InputError

__all__ = ["Grasp", "check_contacts", "UNIT_TOL", "ZERO_NORMAL"]

#: a normal shorter than this (before normalisation) is treated as zero.
ZERO_NORMAL = 1e-12
#: a :class:`Grasp`'s normals have unit length to this tolerance.
UNIT_TOL = 1e-9


def check_contacts(contacts: object, normals: object, *, name: str = "contacts",
                   min_count: int = 1,
                   error: type[InputError] = InputError) -> tuple[np.ndarray, np.ndarray]:
    """Validate contact points and normals; return them as floats, the normals made unit.

    Parameters
    ----------
    contacts : (n, 3) float
        Contact positions.
    normals : (n, 3) float
        Outward normals at the contacts, any non-zero length.
    name : str
        What the points are called in messages ("contacts", "points", "cand_points"...).
    min_count : int
        Fewest contacts accepted.
    error : type
        The :class:`~handlegrasp.errors.InputError` subclass to raise (the caller's own).

    Returns
    -------
    contacts : (n, 3) float
    normals : (n, 3) float, unit length (``normals / |normals|``)

    Raises
    ------
    InputError
        (or ``error``) non-numeric input, wrong shapes, mismatched counts, too few contacts,
        NaN or inf, zero normals; the message says which rows.
    """
    try:
        p = np.asarray(contacts, dtype=float)
        nrm = np.asarray(normals, dtype=float)
    except (TypeError, ValueError) as exc:
        raise error(f"{name} and normals must be numeric arrays: {exc}") from exc
    if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < min_count:
        raise error(f"{name} must have shape (n, 3) with n >= {min_count}, got {p.shape}")
    if nrm.shape != p.shape:
        raise error(f"normals must have the {name}' shape {p.shape} (the same shape: one "
                    f"outward normal per contact), got {nrm.shape}")
    finite = np.isfinite(p).all(axis=1) & np.isfinite(nrm).all(axis=1)
    if not finite.all():
        raise error(f"{name} or normals contain non-finite values (NaN or inf) at rows "
                    f"{np.flatnonzero(~finite)[:10].tolist()}")
    length = np.linalg.norm(nrm, axis=1)
    bad = np.flatnonzero(length < ZERO_NORMAL)
    if bad.size:
        raise error(f"normals for {name} must be non-zero; zero at rows {bad[:10].tolist()}")
    return p, nrm / length[:, None]


@dataclass(frozen=True, eq=False)
class Grasp:
    """n contacts with outward unit normals; unpacks as ``contacts, normals = grasp``.

    The constructor validates (:func:`check_contacts`) and requires the normals to be unit to
    ``UNIT_TOL``, keeping them bit for bit; :meth:`normalised` divides any non-zero normals
    by their length first.

    Attributes
    ----------
    contacts : (n, 3) float
        Contact points.
    normals : (n, 3) float
        Outward unit normals there.
    observed : (n,) bool
        Keyword-only. Per contact, whether it lies on a surface that was seen (a mesh, the
        observed side of a depth view) rather than on a fitted guess at an unseen side; None
        (the default) means all True. The harness starts a guessed contact's finger farther out
        (``envs.TrialConfig.guess_search``) and lets it close until it touches.

    Raises
    ------
    InputError
        Bad shapes, non-finite values, zero or non-unit normals, a bad ``observed``.
    """

    contacts: np.ndarray
    normals: np.ndarray
    observed: np.ndarray | None = field(default=None, kw_only=True)

    def __post_init__(self) -> None:
        c, unit = check_contacts(self.contacts, self.normals)
        n = np.asarray(self.normals, dtype=float)
        off = np.flatnonzero(np.abs(np.linalg.norm(n, axis=1) - 1.0) > UNIT_TOL)
        if off.size:
            raise InputError(f"a Grasp's normals must have unit length (to {UNIT_TOL:g}); rows "
                             f"{off[:10].tolist()} do not: use Grasp.normalised")
        object.__setattr__(self, "contacts", c)
        object.__setattr__(self, "normals", n)
        seen = np.ones(len(c), dtype=bool) if self.observed is None else np.asarray(self.observed)
        if seen.shape != (len(c),) or seen.dtype != bool:
            raise InputError(f"observed must be a ({len(c)},) bool array, one per contact, got "
                             f"{seen.dtype} of shape {seen.shape}")
        object.__setattr__(self, "observed", seen)

    @classmethod
    def normalised(cls, contacts: object, normals: object, *,
                   error: type[InputError] = InputError, observed: object = None) -> Grasp:
        """A grasp of ``(n, 3)`` contacts and ``(n, 3)`` non-zero normals of any length (made
        unit), the failures raised as ``error``; ``observed`` as in the class."""
        return cls(*check_contacts(contacts, normals, error=error), observed=observed)

    @property
    def guessed(self) -> np.ndarray:
        """(n,) bool: the contacts on a fitted guess at an unseen side (``~observed``)."""
        return ~self.observed

    def __iter__(self) -> Iterator[np.ndarray]:
        yield self.contacts
        yield self.normals

    def __len__(self) -> int:
        return 2

    def __getitem__(self, index: int) -> np.ndarray:
        return (self.contacts, self.normals)[index]

    @property
    def fingers(self) -> int:
        """Number of contacts ``n``."""
        return len(self.contacts)
