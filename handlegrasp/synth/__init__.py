"""Synthetic objects with ground-truth part labels: the 12 training templates and novel objects.

``template_spec``/``specs`` describe objects by their superquadric parameters (cheap);
``make_object``/``dataset`` also weld them into one watertight mesh with per-face part labels.
The novel everyday objects of :mod:`handlegrasp.synth.novel` are for evaluation only.
"""

from __future__ import annotations

from handlegrasp.synth.novel import (
    HOLDOUT,
    NOVEL,
    ROOMS,
    make_novel,
    novel_dataset,
    novel_spec,
    novel_specs,
)
from handlegrasp.synth.objects import (
    N_TRAIN,
    N_VARIATIONS,
    RESOLUTION,
    SPLITS,
    SynthObject,
    SynthSpec,
    dataset,
    make_object,
    random_pose,
    specs,
    template_spec,
    transformed,
)
from handlegrasp.synth.templates import TEMPLATES
from handlegrasp.synth.weld import weld

__all__ = [
    "TEMPLATES",
    "N_VARIATIONS",
    "N_TRAIN",
    "SPLITS",
    "RESOLUTION",
    "SynthSpec",
    "SynthObject",
    "template_spec",
    "make_object",
    "specs",
    "dataset",
    "transformed",
    "random_pose",
    "weld",
    "NOVEL",
    "HOLDOUT",
    "ROOMS",
    "novel_spec",
    "make_novel",
    "novel_specs",
    "novel_dataset",
]
