"""``synthetic``: the project's own objects (held-out test variations), true handles known."""

from __future__ import annotations

from .base import BenchObject, Corpus

__all__ = ["SyntheticCorpus"]


class SyntheticCorpus(Corpus):
    """Test-split variations of the 12 templates of ``handlegrasp.synth``, round-robin over the
    templates (``limit=12`` gives one of each), with per-face part labels and the handle label.
    Sizes are already in metres; works with nothing downloaded.
    """

    name = "synthetic"
    description = "handlegrasp.synth test variations of the 12 templates, with true handle labels"

    def __init__(self, seed: int = 0) -> None:
        self.seed = int(seed)

    def objects(self, limit: int | None = None) -> list[BenchObject]:
        from handlegrasp.synth import N_TRAIN, N_VARIATIONS, TEMPLATES, make_object

        total = len(TEMPLATES) * (N_VARIATIONS - N_TRAIN)
        count = total if limit is None else min(int(limit), total)
        out = []
        for i in range(count):
            template = TEMPLATES[i % len(TEMPLATES)]
            variation = N_TRAIN + i // len(TEMPLATES)
            obj = make_object(template, variation, seed=self.seed)
            out.append(BenchObject(
                corpus=self.name, name=f"{template}-{variation:02d}", category=template,
                vertices=obj.mesh.vertices, faces=obj.mesh.faces, face_labels=obj.face_labels,
                handle_label=int(obj.handle), has_handle=True,
                source=f"handlegrasp.synth.make_object({template!r}, {variation}, "
                       f"seed={self.seed})",
            ))
        return out
