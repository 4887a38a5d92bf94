"""The braced grasp: a pinch on the handle and the other contacts on the body beside it, for a
handle too weak to hold its object alone (docs/ARCHITECTURE.md, "Data flow", step 6).

A small loop under a heavy body (a cup's handle, a bag's strap) admits force-closure grasps
that the weight's moment still tears out of the fingers: pinches on a thin loop leave little
lever against it. The gravity score (:func:`handlegrasp.synthesis.generators.score`, the
weight held per unit normal force per finger) tells such grasps apart (CHANGELOG.md, "Braced
grasps"), and a grasp that keeps part of its contacts on the handle and braces the rest on the
body beside it holds several times more.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from handlegrasp.errors import GraspError
from handlegrasp.synthesis.config import SynthesisConfig
from handlegrasp.synthesis.synthesiser import SynthesizedGrasp

__all__ = ["brace"]


def brace(grasp: SynthesizedGrasp, synth: Callable[..., SynthesizedGrasp], unit: Any,
          part_faces: Sequence[np.ndarray], pieces: Sequence[int], completion: Any,
          fingers: int, synthesis: SynthesisConfig | None,
          ) -> tuple[SynthesizedGrasp, bool, str | None]:
    """The handle grasp, or one braced on the body when the handle alone is too weak.

    A grasp whose gravity score is below ``SynthesisConfig.brace_below`` is searched again on
    the whole object (``unit``; with a view's ``completion``, its mesh: the observed surface
    and every part's fitted unseen side) with exactly ``k`` contacts on the handle (the faces
    of the parts ``pieces``, with their fitted sides on a view): ``k = fingers - 1``, then one
    fewer at a time down to ``brace_on``, until one scores ``brace_enough``. The best of them
    replaces the handle's grasp when it scores ``brace_gain`` times as high.

    Parameters
    ----------
    grasp
        The grasp found on the handle (its ``quality`` is the gravity score).
    synth
        ``synth(mesh, faces, on=..., count_on=...)``: the plan's synthesis call.
    unit
        The object's mesh in its unit frame (on a view, the observed surface).
    part_faces : sequence of (m_i,) int
        Each part's faces in ``unit``.
    pieces
        The parts the handle is made of.
    completion
        A single view's :class:`~handlegrasp.view_completion.ViewCompletion`, or None.
    fingers, synthesis
        The plan's finger count and ``SynthesisConfig`` (None: its defaults).

    Returns
    -------
    grasp, braced, note
        The grasp kept, whether it is a braced one, and the note saying why (None when the
        handle grasp was strong enough for no brace to be tried).
    """
    cfg = synthesis if synthesis is not None else SynthesisConfig()
    if not grasp.quality < cfg.brace_below:
        return grasp, False, None
    surface, whole = unit, np.arange(len(unit.faces))
    on = np.concatenate([part_faces[p] for p in pieces])
    if completion is not None:
        surface = completion.mesh
        whole = np.concatenate([whole] + [completion.fitted_faces(q)
                                          for q in range(len(part_faces))])
        on = np.concatenate([completion.region(p, part_faces[p]) for p in pieces])
    weak = (f"the grasp on the handle alone holds {grasp.quality:.2f} of the weight per unit "
            f"finger force (below {cfg.brace_below:g})")
    best, kept, why = None, 0, []
    for k in range(fingers - 1, min(cfg.brace_on, fingers - 1) - 1, -1):
        try:
            alt = synth(surface, whole, on=on, count_on=k)
        except GraspError as exc:
            why.append(f"{k} on the handle: {exc}")
            continue
        if best is None or alt.quality > best.quality:
            best, kept = alt, k
        if alt.quality >= cfg.brace_enough:
            break
    if best is None:
        return grasp, False, f"{weak}; no grasp braced on the body closed (" + "; ".join(why) + ")"
    if not best.quality >= cfg.brace_gain * grasp.quality:
        return grasp, False, (f"{weak}; braced on the body it held {best.quality:.2f}, less "
                              f"than {cfg.brace_gain:g} times as much, so the grasp stays on "
                              "the handle")
    return best, True, (f"{weak}: braced on the body, {kept} of the {fingers} contacts on the "
                        f"handle and the rest beside it, it holds {best.quality:.2f}")
