"""The braced grasp: a pinch on the handle and the other contacts on the body beside it, for a
handle too weak to hold its object alone (docs/ARCHITECTURE.md, "Data flow", step 6).

A small loop under a heavy body (a cup's handle, a bag's strap) admits force-closure grasps
that the weight's moment still tears out of the fingers: two pinches on a thin loop leave little
lever against it. The gravity score (:func:`handlegrasp.synthesis.generators.score`, the
weight held per unit normal force per finger) tells such grasps apart, and a grasp that keeps
part of its contacts on the handle and braces the rest on the body holds several times more.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from handlegrasp.errors import GraspError
from handlegrasp.synthesis.config import SynthesisConfig
from handlegrasp.synthesis.synthesiser import SynthesizedGrasp

__all__ = ["brace"]


def brace(grasp: SynthesizedGrasp, braced: Callable[[np.ndarray, int], SynthesizedGrasp],
          handle_faces: np.ndarray, fingers: int, synthesis: SynthesisConfig | None,
          notes: list[str]) -> tuple[SynthesizedGrasp, bool]:
    """The handle grasp, or one braced on the body when the handle alone is too weak.

    A grasp whose gravity score (the weight held per unit normal force per finger) is below
    ``SynthesisConfig.brace_below`` drops the object in the harness far more often than not (a
    small loop under a heavy body: CHANGELOG.md). ``braced(on, k)`` searches the whole object
    keeping ``k`` contacts on the faces ``on``: first ``fingers - 1``, then one fewer at a
    time down to ``brace_on``, until one scores ``brace_enough``; the best of them replaces
    the handle's grasp when it scores ``brace_gain`` times as high. Returns the grasp and
    whether it is a braced one; ``notes`` says what happened.
    """
    cfg = synthesis if synthesis is not None else SynthesisConfig()
    if not grasp.quality < cfg.brace_below:
        return grasp, False
    weak = (f"the grasp on the handle alone holds {grasp.quality:.2f} of the weight per unit "
            f"finger force (below {cfg.brace_below:g})")
    best, kept, why = None, 0, []
    for k in range(fingers - 1, min(cfg.brace_on, fingers - 1) - 1, -1):
        try:
            alt = braced(handle_faces, k)
        except GraspError as exc:
            why.append(f"{k} on the handle: {exc}")
            continue
        if best is None or alt.quality > best.quality:
            best, kept = alt, k
        if alt.quality >= cfg.brace_enough:
            break
    if best is None:
        notes.append(f"{weak}; no grasp braced on the body closed either (" + "; ".join(why)
                     + ")")
        return grasp, False
    if not best.quality >= cfg.brace_gain * grasp.quality:
        notes.append(f"{weak}; braced on the body it held {best.quality:.2f}, less than "
                     f"{cfg.brace_gain:g} times as much, so the grasp stays on the handle")
        return grasp, False
    notes.append(f"{weak}: braced on the body, {kept} or more of the {fingers} contacts on the "
                 f"handle and the rest beside it, it holds {best.quality:.2f}")
    return best, True
