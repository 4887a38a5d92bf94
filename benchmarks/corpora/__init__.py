"""Benchmark corpora: a registry of :class:`Corpus` classes by name, plus any folder of meshes.

A new corpus is one class (a :class:`Corpus` subclass with a ``name``) and one line in
:data:`CORPORA` below, or ``register(MyCorpus)`` from outside.
"""

from __future__ import annotations

import os
from pathlib import Path

from benchmarks.errors import BenchError
from handlegrasp.errors import choices

from .base import (
    CATEGORY_SIZES,
    DEFAULT_SIZE,
    MAX_FACES,
    BenchObject,
    Corpus,
    realistic_size,
    rescale,
    simplify,
)
from .folder import UP_AXES, FolderCorpus, PSBSegCorpus, psb_seg_dir, read_cla, up_axis
from .novel import NovelCorpus
from .synthetic import SyntheticCorpus
from .ycb import YCB_HANDLED, YCB_OTHERS, YCBCorpus, ycb_dir

__all__ = [
    "BenchObject", "Corpus", "CORPORA", "register", "get_corpus", "corpus_names",
    "SyntheticCorpus", "NovelCorpus", "YCBCorpus", "PSBSegCorpus", "FolderCorpus", "read_cla",
    "psb_seg_dir", "UP_AXES", "up_axis",
    "ycb_dir", "YCB_HANDLED", "YCB_OTHERS", "CATEGORY_SIZES", "DEFAULT_SIZE", "MAX_FACES",
    "realistic_size", "rescale", "simplify",
]

#: name -> corpus class (instantiated without arguments)
CORPORA: dict[str, type[Corpus]] = {}


def register(cls: type[Corpus]) -> type[Corpus]:
    """Add a corpus class to the registry under ``cls.name`` (usable as a decorator)."""
    if not (isinstance(cls, type) and issubclass(cls, Corpus)) or not cls.name:
        raise BenchError(f"a corpus must be a Corpus subclass with a name, got {cls!r}")
    CORPORA[cls.name] = cls
    return cls


for _cls in (SyntheticCorpus, YCBCorpus, NovelCorpus, PSBSegCorpus):
    register(_cls)


def corpus_names() -> list[str]:
    """Registered corpus names."""
    return list(CORPORA)


def get_corpus(name_or_dir: str | os.PathLike[str], up: str | None = None) -> Corpus:
    """The corpus registered as ``name_or_dir``, or a :class:`FolderCorpus` over that folder
    whose meshes stand along ``up`` (an axis name of :data:`UP_AXES`; None: as stored). A
    registered corpus keeps its own up axis.

    Raises
    ------
    BenchError
        Neither a registered name nor an existing folder (the message lists the names), a
        registered corpus whose data is not on this machine, or an unknown ``up``.
    """
    key = os.fspath(name_or_dir)
    cls = CORPORA.get(key)
    if cls is not None:
        corpus = cls()
        if not corpus.available():
            raise BenchError(f"corpus {key!r} is not available on this machine "
                             f"({cls.description})")
        return corpus
    if Path(key).is_dir():
        return FolderCorpus(key, up=up)
    raise BenchError(f"unknown corpus {key!r}: not a folder of meshes and not one of "
                     f"{choices(CORPORA)}")
