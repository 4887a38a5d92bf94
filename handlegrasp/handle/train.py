"""Training HandleNet on the synthetic training set, deterministically from a seed.

Backpropagation (paper IV.B) as full-batch Adam on the binary cross-entropy of both orders of
every training pair, with codes from the ideal parameters and from fitted parts. CPU, float64,
``torch.use_deterministic_algorithms``: the same seed gives the same weights bit for bit.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from handlegrasp.errors import InputError, choices
from handlegrasp.handle.choose import choose_handle
from handlegrasp.handle.data import SOURCES, object_codes, pairs
from handlegrasp.handle.net import HandleNet, from_torch, torch_module
from handlegrasp.handle.weights import save_weights

__all__ = [
    "EPOCHS",
    "LEARNING_RATE",
    "WEIGHT_DECAY",
    "DATA_SEED",
    "RECOVERED_EVERY",
    "fit_network",
    "accuracy",
    "train",
]

EPOCHS = 3000
LEARNING_RATE = 0.02
WEIGHT_DECAY = 3e-3  # small weights: tanh units that do not saturate, steadier on novel shapes
DATA_SEED = 0  # the seed of the synthetic objects (the network's seed is train's `seed`)
# Fitted ("recovered") and segmented codes come from every RECOVERED_EVERY-th training variation
# of each template: fitting and segmenting cost a few tenths of a second per object, and a third
# of the 432 keeps `handlegrasp train` under 2 minutes while every template still shows 12.
RECOVERED_EVERY = 3
DEFAULT_OUT = "handlenet.npz"


def fit_network(x: np.ndarray, y: np.ndarray, seed: int = 0, epochs: int = EPOCHS) -> HandleNet:
    """Train the 16-5-1 network on inputs ``x`` (n, 16) and targets ``y`` (n,) in {0, 1}."""
    import torch

    if isinstance(epochs, bool) or not isinstance(epochs, (int, np.integer)) or epochs < 1:
        raise InputError(f"epochs must be a positive int, got {epochs!r}")
    mean = x.mean(axis=0)
    scale = x.std(axis=0)
    scale[scale < 1e-6] = 1.0  # a constant input stays as it is
    previous = torch.are_deterministic_algorithms_enabled(), torch.get_num_threads()
    torch.use_deterministic_algorithms(True)
    torch.set_num_threads(1)  # a tiny network: threads only add overhead (and contention)
    try:
        torch.manual_seed(seed)
        module = torch_module(generator=torch.Generator().manual_seed(int(seed)))
        optimiser = torch.optim.Adam(
            module.parameters(), lr=LEARNING_RATE, weight_decay=WEIGHT_DECAY
        )
        inputs = torch.from_numpy((x - mean) / scale)
        targets = torch.from_numpy(y.astype(np.float64))
        loss_fn = torch.nn.BCEWithLogitsLoss()
        for _ in range(int(epochs)):
            optimiser.zero_grad()
            loss = loss_fn(module(inputs)[:, 0], targets)
            loss.backward()
            optimiser.step()
    finally:
        torch.use_deterministic_algorithms(previous[0])
        torch.set_num_threads(previous[1])
    return from_torch(module, mean, scale)


def accuracy(net: HandleNet, codes: Sequence, handles: Sequence[int]) -> float:
    """Share of objects whose chosen part is the labelled handle (None codes left out).

    ``codes`` items as in :func:`~handlegrasp.handle.data.pairs`: arrays (judged against
    ``handles``) or ``(codes, handle mask)`` pairs (right when the chosen segment is a handle one).
    """
    hits = []
    for c, h in zip(codes, handles, strict=True):
        if c is None:
            continue
        if isinstance(c, tuple):
            hits.append(bool(c[1][choose_handle(c[0], net)[0]]) if len(c[0]) else False)
        else:
            hits.append(choose_handle(c, net)[0] == h)
    return float(np.mean(hits)) if hits else float("nan")


def train(
    out: str | os.PathLike | None = None,
    seed: int = 0,
    *,
    epochs: int = EPOCHS,
    sources: Sequence[str] = SOURCES,
) -> dict:
    """Train HandleNet on the synthetic training split and write the weights.

    Parameters
    ----------
    out
        Where to write the ``.npz`` weights (default ``handlenet.npz`` in the working folder).
        The shipped file is ``handlegrasp/handle/weights.npz``, made by ``seed=0``.
    seed
        Seed of the network's initialisation.
    epochs
        Full-batch training steps.
    sources
        Which codes to train on: any of ``"ideal"``, ``"recovered"`` (fitted true parts) and
        ``"segmented"`` (the pipeline's own segments, fitted).

    Returns
    -------
    dict
        ``path``, ``seed``, ``epochs``, ``sources``, ``seconds`` (wall), ``cpu_seconds`` and
        ``metrics`` (training accuracy on each source, test accuracy on ideal codes).
    """
    from handlegrasp.synth import specs

    sources = tuple(sources)
    if not sources or any(s not in SOURCES for s in sources):
        raise InputError(f"sources must be a non-empty subset of {choices(SOURCES)}, got {sources}")
    start, cpu_start = time.perf_counter(), time.process_time()
    train_specs = specs("train", DATA_SEED)
    subset = train_specs[::RECOVERED_EVERY]
    subsets = {"ideal": train_specs, "recovered": subset, "segmented": subset}
    codes = {s: object_codes(subsets[s], s, DATA_SEED) for s in sources}
    labels = {s: [spec.handle for spec in subsets[s]] for s in sources}
    xs, ys = zip(*(pairs(codes[s], labels[s]) for s in sources), strict=True)
    net = fit_network(np.concatenate(xs), np.concatenate(ys), seed, epochs)

    test_specs = specs("test", DATA_SEED)
    test_ideal = object_codes(test_specs, "ideal")
    metrics = {f"train_{s}": accuracy(net, codes[s], labels[s]) for s in sources}
    metrics["test_ideal"] = accuracy(net, test_ideal, [s.handle for s in test_specs])
    meta = {
        "seed": int(seed),
        "epochs": int(epochs),
        "sources": list(sources),
        "data_seed": DATA_SEED,
        "recovered_every": RECOVERED_EVERY,
        "unfitted": {s: sum(c is None for c in codes[s]) for s in sources},
        "metrics": metrics,
    }
    path = save_weights(Path(DEFAULT_OUT) if out is None else Path(out), net, meta)
    return {"path": str(path), **meta, "seconds": round(time.perf_counter() - start, 2),
            "cpu_seconds": round(time.process_time() - cpu_start, 2)}
