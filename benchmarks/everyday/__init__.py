"""Everyday objects outside the training templates, built as CAD models are: primitives fused
into one watertight shell, each face labelled by the solid it lies on (``objects.py``; the
benchmark is ``benchmarks/handle_everyday.py``); also as assemblies of closed shells and as
low-poly models (a coarse :class:`Detail`)."""

from benchmarks.everyday.objects import (
    KINDS,
    EverydayObject,
    Kind,
    assemble,
    build,
    fuse,
    kind_names,
    shells,
)
from benchmarks.everyday.shapes import FULL, Detail

__all__ = ["FULL", "KINDS", "Detail", "EverydayObject", "Kind", "assemble", "build", "fuse",
           "kind_names", "shells"]
