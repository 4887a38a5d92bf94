"""``novel``: everyday objects the handle network never saw (``handlegrasp.synth.novel``), upright,
with the part people grasp labelled."""

from __future__ import annotations

from .base import BenchObject, Corpus

__all__ = ["NovelCorpus"]


class NovelCorpus(Corpus):
    """The 20 novel kitchen, workshop, bathroom and garden objects (pan, ladle, screwdriver,
    rake...), variation after variation (``limit=20`` gives one of each), in their natural
    upright pose and size (metres), with per-face part labels and the handle label."""

    name = "novel"
    description = "handlegrasp.synth.novel everyday objects (never trained on), true handles"

    def __init__(self, seed: int = 0, variations: int = 5) -> None:
        self.seed = int(seed)
        self.variations = int(variations)

    def objects(self, limit: int | None = None) -> list[BenchObject]:
        from handlegrasp.synth import NOVEL, make_novel

        names = list(NOVEL)
        total = len(names) * self.variations
        count = total if limit is None else min(int(limit), total)
        out = []
        for i in range(count):
            name, variation = names[i % len(names)], i // len(names)
            obj = make_novel(name, variation, seed=self.seed, posed=False)
            out.append(BenchObject(
                corpus=self.name, name=f"{name}-{variation:02d}", category=name,
                vertices=obj.mesh.vertices, faces=obj.mesh.faces, face_labels=obj.face_labels,
                handle_label=int(obj.handle), has_handle=True,
                source=f"handlegrasp.synth.make_novel({name!r}, {variation}, seed={self.seed}, "
                       "posed=False)",
                meta={"room": NOVEL[name][0]},
            ))
        return out
