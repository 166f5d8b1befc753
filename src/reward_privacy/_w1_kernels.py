"""Compiled (numba) elementwise steps of the hand-written W-1 trainer (``anti_rewards._w1_once``).

Each kernel fuses a few numpy expressions into one call, with the same IEEE operations in the same
order, so the bits are those of the numpy expressions (and of torch autograd, which
``tests/planners/test_w1_handwritten.py`` checks end to end); the reductions stay torch's.
"""

from __future__ import annotations

import numba

__all__ = ["loss_grad", "loss_scale_terms", "sn_weight_grad", "sn_weighted_g"]


@numba.njit(cache=True, error_model="numpy")
def loss_scale_terms(d, y, norm, c, out):  # pragma: no cover (compiled)
    """``out = d * ((norm * y / c) / c)`` (N,): the terms of dL/dc for ``R = norm * y / c``."""
    for i in range(d.shape[0]):
        out[i] = d[i] * (((norm * y[i]) / c) / c)


@numba.njit(cache=True, error_model="numpy")
def loss_grad(neg_d, y, norm, c, g_n, n_y, out):  # pragma: no cover (compiled)
    """``out = (neg_d / c) * norm``, then ``out += g_n * (y / n_y)`` unless ``n_y == 0``: dL/dy (N,)."""
    for i in range(neg_d.shape[0]):
        out[i] = (neg_d[i] / c) * norm
    if n_y != 0.0:
        for i in range(neg_d.shape[0]):
            out[i] = out[i] + g_n * (y[i] / n_y)


@numba.njit(cache=True, error_model="numpy")
def sn_weighted_g(W_sn, sigma, G, out):  # pragma: no cover (compiled)
    """``out = (W_sn / sigma) * G`` (O, I): the terms of ``-g_sigma``."""
    O, I = W_sn.shape
    for o in range(O):
        for i in range(I):
            out[o, i] = (W_sn[o, i] / sigma) * G[o, i]


@numba.njit(cache=True, error_model="numpy")
def sn_weight_grad(G, sigma, g_sigma, u, v, tmp, gW):  # pragma: no cover (compiled)
    """``tmp = outer(g_sigma * u, v)``, ``gW = G / sigma + tmp`` (O, I): dL/dW of a spectral-norm layer."""
    O, I = G.shape
    for o in range(O):
        gu = g_sigma * u[o]
        for i in range(I):
            t = gu * v[i]
            tmp[o, i] = t
            gW[o, i] = G[o, i] / sigma + t
