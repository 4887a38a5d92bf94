"""Small batched linear algebra helpers, tuned for many tiny products on a busy machine.

Two numpy behaviours dominate the n-th finger search's time unless avoided:

* OpenBLAS starts threads for one big tall-thin product (``(24576, 3) @ (3, 16)``), which on a
  busy machine costs far more than the same product as a stack of small ones, so tall products
  go through :func:`small_matmul`.
* A reduction over a short middle axis (``x.max(axis=1)`` for ``(k, 6, g)``) runs a short
  inner loop per element and is slower than a chain of element-wise maxima over the slices
  (:func:`max_mid`).

(The timings behind both are in CHANGELOG.md.)
"""

from __future__ import annotations

import numpy as np

__all__ = ["SERIAL_FLOPS", "small_matmul", "wide_matmul", "max_mid", "min_mid"]


#: products of at most this many multiply-adds run on one thread in OpenBLAS (its threshold is
#: 4 x 65536 = 262144); the helpers below split bigger ones into pieces under it.
SERIAL_FLOPS = 131072


def wide_matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` for a small ``a`` and a wide ``b``, column block by column block, each product
    small enough to run on one thread (see :func:`small_matmul` for why).

    Parameters
    ----------
    a : (m, p) float
    b : (p, n) float

    Returns
    -------
    (m, n) float
    """
    m, p = a.shape
    n = b.shape[1]
    step = max(64, SERIAL_FLOPS // max(m * p, 1))
    if n <= step:
        return a @ b
    out = np.empty((m, n), dtype=np.result_type(a, b))
    for lo in range(0, n, step):
        out[:, lo:lo + step] = a @ b[:, lo:lo + step]
    return out


def small_matmul(a: np.ndarray, b: np.ndarray, block: int = 64) -> np.ndarray:
    """``a @ b`` for a tall ``a`` and a small ``b``, as a stack of products of ``block`` rows.

    OpenBLAS runs such small products on one thread, while one big product starts threads that
    on a busy machine cost far more than the product itself (CHANGELOG.md has the timings).

    Parameters
    ----------
    a : (n, p) float
    b : (p, q) float
    block : int

    Returns
    -------
    (n, q) float
    """
    n, p = a.shape
    full = n - n % block
    out = np.empty((n, b.shape[1]), dtype=np.result_type(a, b))
    if full:
        np.matmul(a[:full].reshape(-1, block, p), b,
                  out=out[:full].reshape(-1, block, b.shape[1]))
    if n > full:
        out[full:] = a[full:] @ b
    return out


def max_mid(x: np.ndarray) -> np.ndarray:
    """``x.max(axis=1)`` for a ``(k, m, ...)`` array with a short axis 1 (chained maxima).

    Parameters
    ----------
    x : (k, m, ...) float, m >= 1

    Returns
    -------
    (k, ...) float
    """
    return _chained(x, np.maximum)


def min_mid(x: np.ndarray) -> np.ndarray:
    """``x.min(axis=1)`` for a ``(k, m, ...)`` array with a short axis 1 (chained minima)."""
    return _chained(x, np.minimum)


def _chained(x: np.ndarray, op: np.ufunc) -> np.ndarray:
    out = x[:, 0].copy()
    for i in range(1, x.shape[1]):
        op(out, x[:, i], out=out)
    return out
