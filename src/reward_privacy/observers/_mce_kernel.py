"""Compiled (numba) learner occupancy of MCE-IRL on a sparse P: soft VI at temperature 1, forward pass.

The same recursions as :func:`reward_privacy.observers.mce_paper.torch_soft_occupancy` (tested equal to
1e-10): ``Q[t](s, a) = r(s) + gamma sum_s2 P[s, a, s2] V[t+1](s2)``, ``V[t] = logsumexp_a Q[t]``,
``pi_t = exp(Q[t] - V[t])``; ``d_0 = start``, ``d_{t+1} = sum_{s,a} d_t pi_t P``, output
``sum_{t<terms} gamma^t d_t``. On a grid world each (s, a) has 3-4 successors, so the loops cost a few
multiply-adds and one exp per (t, s, a): 2-3x faster than batched torch products at the paper's sizes,
whose time is per-step dispatch. Single-threaded (Snakemake runs one job per core).
"""

from __future__ import annotations

import numba
import numpy as np
import scipy.sparse as sp


@numba.njit(cache=True)
def _occupancy_kernel(indptr, indices, data, r, start, gamma, H, terms, A, out):  # pragma: no cover (compiled)
    B, S = r.shape
    pi = np.empty((H, S, A))
    V = np.empty(S)
    Vn = np.zeros(S)
    d = np.empty(S)
    dn = np.empty(S)
    for b in range(B):
        for s in range(S):
            Vn[s] = 0.0
        for t in range(H - 1, -1, -1):
            for s in range(S):
                m = -np.inf
                for a in range(A):
                    row = s * A + a
                    acc = 0.0
                    if t < H - 1:
                        for k in range(indptr[row], indptr[row + 1]):
                            acc += data[k] * Vn[indices[k]]
                    qa = r[b, s] + gamma * acc
                    pi[t, s, a] = qa
                    if qa > m:
                        m = qa
                z = 0.0
                for a in range(A):
                    e = np.exp(pi[t, s, a] - m)
                    pi[t, s, a] = e
                    z += e
                V[s] = m + np.log(z)
                for a in range(A):
                    pi[t, s, a] /= z
            for s in range(S):
                Vn[s] = V[s]
        w = 1.0
        for s in range(S):
            d[s] = start[s]
            out[b, s] = start[s]
        for t in range(terms - 1):
            for s in range(S):
                dn[s] = 0.0
            for s in range(S):
                ds = d[s]
                if ds == 0.0:
                    continue
                for a in range(A):
                    x = ds * pi[t, s, a]
                    row = s * A + a
                    for k in range(indptr[row], indptr[row + 1]):
                        dn[indices[k]] += x * data[k]
            w *= gamma
            for s in range(S):
                d[s] = dn[s]
                out[b, s] += w * dn[s]


class SparseLearnerOccupancy:
    """``occ(r (B, S)) -> (B, S)``: the learner's discounted state occupancy over ``terms`` steps."""

    def __init__(self, P: np.ndarray, start: np.ndarray, gamma: float, horizon: int, terms: int | None = None):
        S, A, _ = P.shape
        csr = sp.csr_matrix(np.asarray(P, dtype=np.float64).reshape(S * A, S))
        csr.sort_indices()
        self.indptr = csr.indptr.astype(np.int64)
        self.indices = csr.indices.astype(np.int64)
        self.data = csr.data.astype(np.float64)
        self.start = np.ascontiguousarray(start, dtype=np.float64)
        self.gamma, self.H, self.A = float(gamma), int(horizon), int(A)
        self.terms = self.H + 1 if terms is None else int(terms)
        if self.terms > self.H + 1:
            raise ValueError(f"terms: {self.terms}; at most horizon + 1 = {self.H + 1}")

    def __call__(self, r: np.ndarray) -> np.ndarray:
        r = np.ascontiguousarray(r, dtype=np.float64)
        out = np.empty_like(r)
        _occupancy_kernel(self.indptr, self.indices, self.data, r, self.start, self.gamma, self.H, self.terms,
                          self.A, out)
        return out
