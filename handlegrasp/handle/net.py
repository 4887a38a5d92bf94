"""HandleNet: the paper's 16-5-1 perceptron that says which of two parts is the handle.

Input: the 8-number codes of two parts, concatenated (16); one hidden layer of 5 tanh units;
one sigmoid output, the probability that the FIRST part is the one people grasp (paper IV.B).
The inputs are standardised by a fixed affine map learnt with the weights (part of the file).

Inference is plain numpy (:class:`HandleNet`), so choosing a handle never imports torch;
training builds the same network in torch (:func:`torch_module`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from handlegrasp.errors import InputError, WeightsError

__all__ = ["HandleNet", "CODE_SIZE", "N_INPUTS", "N_HIDDEN", "torch_module", "from_torch"]

CODE_SIZE = 8  # (e1, e2, a1/s, a2/s, a3/s, kx, ky, bend) per part, paper III.D
N_INPUTS = 2 * CODE_SIZE
N_HIDDEN = 5

_SHAPES = {
    "w1": (N_HIDDEN, N_INPUTS),
    "b1": (N_HIDDEN,),
    "w2": (1, N_HIDDEN),
    "b2": (1,),
    "mean": (N_INPUTS,),
    "scale": (N_INPUTS,),
}


@dataclass(frozen=True)
class HandleNet:
    """Weights of the 16-5-1 network (read-only arrays).

    Attributes
    ----------
    w1 : (5, 16) float
    b1 : (5,) float
    w2 : (1, 5) float
    b2 : (1,) float
    mean, scale : (16,) float
        Inputs are mapped to ``(x - mean) / scale`` before the first layer.
    """

    w1: np.ndarray
    b1: np.ndarray
    w2: np.ndarray
    b2: np.ndarray
    mean: np.ndarray
    scale: np.ndarray

    def __post_init__(self) -> None:
        for name, shape in _SHAPES.items():
            try:
                arr = np.array(getattr(self, name), dtype=np.float64)
            except (TypeError, ValueError) as exc:
                raise WeightsError(f"weight {name!r} is not numeric: {exc}") from None
            if arr.shape != shape:
                raise WeightsError(
                    f"weight {name!r} has shape {arr.shape}; the 16-5-1 network needs {shape}"
                )
            if not np.isfinite(arr).all():
                raise WeightsError(f"weight {name!r} has non-finite values")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if np.any(self.scale <= 0):
            raise WeightsError("input scales must be positive")

    def arrays(self) -> dict[str, np.ndarray]:
        """The weights by name (what a weights file stores)."""
        return {name: getattr(self, name) for name in _SHAPES}

    def prob_first(self, pairs: np.ndarray) -> np.ndarray:
        """Probability that the first part of each pair is the handle.

        Parameters
        ----------
        pairs : (n, 16) float
            Code of part a, then code of part b.

        Returns
        -------
        (n,) float in (0, 1)
        """
        x = np.asarray(pairs, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != N_INPUTS or not np.isfinite(x).all():
            raise InputError(f"pairs must be a finite (n, {N_INPUTS}) array, got shape {x.shape}")
        h = np.tanh(((x - self.mean) / self.scale) @ self.w1.T + self.b1)
        z = (h @ self.w2.T + self.b2)[:, 0]
        return 1.0 / (1.0 + np.exp(-z))


def torch_module(net: HandleNet | None = None, generator=None):  # -> torch.nn.Sequential
    """The same network as a torch module (standardisation excluded), for training.

    Initialised from ``net`` when given, else randomly from ``generator`` (a torch.Generator).
    """
    import torch

    module = torch.nn.Sequential(
        torch.nn.Linear(N_INPUTS, N_HIDDEN), torch.nn.Tanh(), torch.nn.Linear(N_HIDDEN, 1)
    ).double()
    with torch.no_grad():
        if net is not None:
            module[0].weight.copy_(torch.from_numpy(net.w1))
            module[0].bias.copy_(torch.from_numpy(net.b1))
            module[2].weight.copy_(torch.from_numpy(net.w2))
            module[2].bias.copy_(torch.from_numpy(net.b2))
        else:
            for layer in (module[0], module[2]):
                bound = 1.0 / np.sqrt(layer.in_features)
                layer.weight.uniform_(-bound, bound, generator=generator)
                layer.bias.uniform_(-bound, bound, generator=generator)
    return module


def from_torch(module, mean: np.ndarray, scale: np.ndarray) -> HandleNet:
    """Freeze a trained torch module into a :class:`HandleNet`."""
    return HandleNet(
        w1=module[0].weight.detach().numpy().copy(),
        b1=module[0].bias.detach().numpy().copy(),
        w2=module[2].weight.detach().numpy().copy(),
        b2=module[2].bias.detach().numpy().copy(),
        mean=mean,
        scale=scale,
    )
