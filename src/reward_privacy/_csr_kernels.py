"""Compiled (numba) steps of the finite-horizon soft VI and occupancy on a CSR transition model.

Each kernel does the arithmetic of the numpy / scipy expressions it replaces in :mod:`.solvers`, in
the same order, so the bits are the same (``tests/core/test_csr_kernels.py`` checks them against the
numpy path on the paper's grid worlds and on random sparse MDPs):

- a CSR product row is ``((0 + a_0 x_0) + a_1 x_1) + ...`` over the row's stored entries in order,
  as scipy's ``csr_matvec`` / ``csr_matvecs`` (no fused multiply-add: scipy's wheels are built
  without FMA and numba does not contract);
- ``z.sum(axis=-1)`` over A < 8 actions is numpy's sequential loop (numpy switches to 8-way pairwise
  sums at 8 terms, so callers keep numpy for A >= 8);
- ``exp`` and ``log`` stay numpy calls between the kernels (numpy's SIMD ``exp`` / ``log`` round
  differently from libm in a few ulp).

Arrays: ``indptr``, ``indices``, ``data`` of a CSR matrix; batches flattened to a leading ``nb``.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["MAX_SEQUENTIAL_A", "add_max", "backup_max", "normalise", "occupancy_csr"]

MAX_SEQUENTIAL_A = 7  # numpy sums up to 7 terms one after another


@numba.njit(cache=True, error_model="numpy", inline="always")
def _max_shift(q, b, s, A, m, x):  # pragma: no cover (compiled)
    """``m[b, s] = max_a q[b, s*A + a]`` (numpy's max: a NaN sticks, nothing compares greater than it)
    and ``x[b, s*A + a] = q[b, s*A + a] - m[b, s]``."""
    mx = -np.inf
    for a in range(A):
        qa = q[b, s * A + a]
        if qa > mx or qa != qa:
            mx = qa
    m[b, s] = mx
    for a in range(A):
        x[b, s * A + a] = q[b, s * A + a] - mx


@numba.njit(cache=True, error_model="numpy")
def backup_max(indptr, indices, data, v, r, gamma, A, q, m, x):  # pragma: no cover (compiled)
    """One soft-VI backup. ``v`` (nb, S) the next step's values, or an empty (nb, 0) array at the
    last step (``Q = r``); ``r`` (nb, S*A). Writes ``q = r + gamma (P v)`` (nb, S*A), its row max over
    actions ``m`` (nb, S) and ``x = q - m`` (nb, S*A). NaN propagates to ``m`` as numpy's max."""
    nb, SA = r.shape
    S = SA // A
    last = v.shape[1] == 0
    for b in range(nb):
        for s in range(S):
            for a in range(A):
                row = s * A + a
                if last:
                    q[b, row] = r[b, row]
                else:
                    acc = 0.0
                    for jj in range(indptr[row], indptr[row + 1]):
                        acc += data[jj] * v[b, indices[jj]]
                    q[b, row] = r[b, row] + gamma * acc
            _max_shift(q, b, s, A, m, x)


@numba.njit(cache=True, error_model="numpy")
def add_max(pv, r, gamma, A, q, m, x):  # pragma: no cover (compiled)
    """:func:`backup_max` after the product: ``pv`` (nb, S*A) is ``P v`` computed by the caller (a dense
    BLAS product, kept in numpy so that its bits are numpy's), or an empty (nb, 0) array at the last
    step (``Q = r``). Writes ``q = r + gamma pv``, ``m`` and ``x = q - m`` as :func:`backup_max`."""
    nb, SA = r.shape
    S = SA // A
    last = pv.shape[1] == 0
    for b in range(nb):
        for s in range(S):
            for a in range(A):
                row = s * A + a
                q[b, row] = r[b, row] if last else r[b, row] + gamma * pv[b, row]
            _max_shift(q, b, s, A, m, x)


@numba.njit(cache=True, error_model="numpy")
def normalise(z, A, zs, pi):  # pragma: no cover (compiled)
    """``zs = z.sum(axis=-1)`` (sequential over A < 8 actions) and ``pi = z / zs`` for ``z`` (nb, S*A);
    ``zs`` (nb, S), ``pi`` (nb, S*A)."""
    nb, SA = z.shape
    S = SA // A
    for b in range(nb):
        for s in range(S):
            acc = 0.0
            for a in range(A):
                acc += z[b, s * A + a]
            zs[b, s] = acc
            for a in range(A):
                pi[b, s * A + a] = z[b, s * A + a] / acc


@numba.njit(cache=True, error_model="numpy")
def occupancy_csr(indptr_T, indices_T, data_T, pi, stationary, start, gamma, H, rho):  # pragma: no cover
    """Discounted finite-horizon occupancy ``rho`` (nb, S*A) (zeroed by the caller) of policies ``pi``
    (nb, H, S*A), or (nb, 1, S*A) if ``stationary``, from ``start`` (nb, S), with the transpose
    ``P^T`` (S, S*A) as CSR: ``sa = d pi_t``, ``rho += g sa``, ``d = sa P``, ``g *= gamma``."""
    nb, S = start.shape
    SA = rho.shape[1]
    A = SA // S
    d = start.copy()
    sa = np.empty(SA)
    for b in range(nb):
        g = 1.0
        for t in range(H):
            ti = 0 if stationary else t
            for s in range(S):
                ds = d[b, s]
                for a in range(A):
                    k = s * A + a
                    val = ds * pi[b, ti, k]
                    sa[k] = val
                    rho[b, k] += g * val
            if t + 1 < H:
                for s2 in range(S):
                    acc = 0.0
                    for jj in range(indptr_T[s2], indptr_T[s2 + 1]):
                        acc += data_T[jj] * sa[indices_T[jj]]
                    d[b, s2] = acc
            g *= gamma
