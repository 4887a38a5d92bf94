"""A cap, knob or end piece is not the grip when a grip-shaped part is beside it.

A bottle's cap, a screwdriver's end cap, a toothbrush's head or a ladle's bowl is small and
compact; the part beside it that is long and round in section (the bottle's body, the tool's
grip) is what the hand closes around. On real bottles the network's pair scores between the two
sit near 1/2 and follow small changes of the fits (YCB's bleach cleanser and mustard bottle
turned to their caps when the fitter changed), so the pair is settled here from the parts'
principal spreads, measured on the mesh (:class:`~handlegrasp.handle.standout.PartShapes`).

A part with no grip-shaped neighbour keeps its chance: a lid's knob beside a flat plate, a
pot's lugs beside its compact body. Every threshold is one the stand-out rule already states.
"""

from __future__ import annotations

import numpy as np

from handlegrasp.handle.standout import GRIP_BULK, GRIP_ELONGATION, PartShapes

__all__ = ["GRIP_ROUNDNESS", "cap_rule"]

# A grip's section: its second spread at most 1/0.6 of its smallest (a bottle or a round or oval
# handle: 1-1.6); a knife's flat handle, a blade or a plate is flatter and is left alone.
GRIP_ROUNDNESS = 0.6


def cap_rule(shapes: PartShapes) -> np.ndarray:
    """Which pairs the rule settles.

    Parameters
    ----------
    shapes : PartShapes
        Of the S parts being compared.

    Returns
    -------
    (S, S) bool
        ``V[a, b]`` is True where part a is a cap (compact: largest spread under
        ``GRIP_ELONGATION`` times its smallest, and small: hull at most ``GRIP_BULK`` of the
        object's) and part b is grip-shaped (elongated, round in section), so b wins the pair.
        Never True for both orders (a cap is not elongated); the diagonal is False.
    """
    spread = np.maximum(shapes.spread, np.finfo(float).tiny)
    elongated = spread[:, 0] / spread[:, 2] >= GRIP_ELONGATION
    cap = ~elongated & (shapes.bulk <= GRIP_BULK)
    grip = elongated & (spread[:, 2] / spread[:, 1] >= GRIP_ROUNDNESS)
    rule = cap[:, None] & grip[None, :]
    np.fill_diagonal(rule, False)
    return rule
