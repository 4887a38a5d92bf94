"""A geometric second opinion on the network: a thin blade or shaft is not the grip.

The 16-5-1 network sees only two 8-number codes and learns from 12 templates; among them only
the knife shows a thick grip beside a much thinner working part. On novel tools of that kind
(a screwdriver's shaft, a file's blade, a trowel's blade) the network follows its stronger
lesson, "the longer part is the handle", and picks the thin part. This rule states the human
criterion directly, from the same codes and so just as invariant to pose and scale:

    a straight part whose thickness is under ``THIN_RATIO`` of another part's, when
    that other part is itself elongated and round enough in section to close a hand around,
    is a blade, shaft or tang: the other part wins the pair.

Curved parts are never vetoed (a mug's handle is thin beside its body and is still the handle),
and the grip must be elongated (a spoon's bowl or a pan's body is thick but no grip).

The same criterion covers plates: a flat part (thickness under ``FLAT_RATIO`` of its width: a
pan's body, a mirror's disk, a saw's or a spatula's blade) loses to a STRAIGHT grip beside it
(roundness at least ``FLAT_GRIP_ROUNDNESS``: a pan's handle is an oval bar). The 12 templates
teach the opposite only with a curved part (the pocket watch's ring), which this never involves.
A third clause covers blades too thin to hold beside a short grip of any section: a straight
sheet (thickness under ``SHEET_RATIO`` of its width: a saw's, a scraper's or a cleaver's blade)
loses to a part more than ``1 / SHEET_THIN`` times as thick that is no longer than the sheet.
The saw's grip is a flat block, not an oval bar, so the clauses above leave its pair to the
network, which picks the long blade. The length condition keeps a thin tab that sticks out
of a larger body (a pot's lug) the handle: there the thick part is the longer one.

On the 12 training templates the rules agree with every human label they fire on.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "THIN_RATIO",
    "GRIP_ELONGATION",
    "GRIP_ROUNDNESS",
    "STRAIGHT_BEND",
    "FLAT_RATIO",
    "FLAT_GRIP_ROUNDNESS",
    "SHEET_RATIO",
    "SHEET_THIN",
    "part_dimensions",
    "thin_part_veto",
]

# A blade or shaft is under 0.3 of the grip's thickness. Real ones are thinner (a 6 mm
# screwdriver shaft beside a 34 mm grip: 0.18), but fitted sizes blur the ratio: a tapered
# grip's a1, a2 are its mean section and a thin shaft's fit is a little thick (YCB's Phillips
# screwdriver codes at 0.26). Against 0.25: training labels and held-out scores unchanged, one
# more novel object right.
THIN_RATIO = 0.3
GRIP_ELONGATION = 2.0  # a grip is at least twice as long as it is wide
GRIP_ROUNDNESS = 0.6  # ... and at least 0.6 as thick as it is wide (a hand closes around it)
STRAIGHT_BEND = 0.5  # |bend| (radians, the code's dimensionless bending) below this is straight
FLAT_RATIO = 0.3  # thickness under 0.3 of the width: a plate, disk or blade
FLAT_GRIP_ROUNDNESS = 0.5  # an oval bar still fills the hand beside a plate
SHEET_RATIO = 0.1  # thickness under a tenth of the width: a blade or a panel, not a grip
SHEET_THIN = 0.15  # ... and under 0.15 of the grip's thickness (a 1 mm saw blade, a 7 mm grip)

_SIZES = slice(2, 5)  # a1/s, a2/s, a3/s in the part code
_BEND = 7


def part_dimensions(codes: np.ndarray) -> np.ndarray:
    """Sizes of each part sorted ascending: thickness, width, length.

    Parameters
    ----------
    codes : (S, 8) float

    Returns
    -------
    (S, 3) float
    """
    return np.sort(np.abs(np.asarray(codes, dtype=float)[:, _SIZES]), axis=1)


def thin_part_veto(codes: np.ndarray) -> np.ndarray:
    """Which pairs the rule settles.

    Parameters
    ----------
    codes : (S, 8) float

    Returns
    -------
    (S, S) bool
        ``V[a, b]`` is True where part a is a blade, shaft or plate beside grip b, so b wins
        the pair. Never True for both orders of a pair (a grip or bar is neither thinner than
        what it beats nor flat, and a sheet is never much thicker than a sheet it beats); the
        diagonal is False.
    """
    c = np.asarray(codes, dtype=float)
    dims = part_dimensions(c)
    thickness, width, length = dims[:, 0], dims[:, 1], dims[:, 2]
    elongation = length / np.maximum(width, 1e-12)
    roundness = thickness / np.maximum(width, 1e-12)
    straight = np.abs(c[:, _BEND]) < STRAIGHT_BEND
    grip = (elongation >= GRIP_ELONGATION) & (roundness >= GRIP_ROUNDNESS)
    thinner = thickness[:, None] < THIN_RATIO * thickness[None, :]
    flat = roundness < FLAT_RATIO
    bar = straight & (elongation >= GRIP_ELONGATION) & (roundness >= FLAT_GRIP_ROUNDNESS)
    sheet = straight & (roundness < SHEET_RATIO)
    blade = (sheet[:, None] & (thickness[:, None] < SHEET_THIN * thickness[None, :])
             & (length[None, :] <= length[:, None]))
    veto = ((straight[:, None] & grip[None, :] & thinner) | (flat[:, None] & bar[None, :])
            | blade)
    np.fill_diagonal(veto, False)
    return veto
