"""Batched finite-horizon soft VI and occupancy for the searches, on a sparse P where P is sparse.

The same recursions as ``solvers.soft_vi`` / ``solvers.occupancy`` (tested equal to 1e-10); the
difference is only how ``sum_s2 P[s, a, s2] V[s2]`` is computed: a CSR product when under a quarter of
P's entries are non-zero (Four Rooms, Frozen Lake), a dense one otherwise. BLAS runs single-threaded
here (small products; multi-threading only contends on a shared machine).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from threadpoolctl import threadpool_limits

from ..mdp import TabularMDP

_CACHE: dict[int, tuple] = {}


def _ops(mdp: TabularMDP):
    key = id(mdp)
    hit = _CACHE.get(key)
    if hit is not None and hit[0] is mdp:
        return hit[1], hit[2]
    S, A = mdp.n_states, mdp.n_actions
    Pf = mdp.P.reshape(S * A, S)
    if np.count_nonzero(Pf) < 0.25 * Pf.size:
        Pf_sp = sp.csr_matrix(Pf)
        PT_sp = sp.csr_matrix(Pf.T)
        back = lambda V: (Pf_sp @ V.T).T  # noqa: E731  (b, S*A)
        fwd = lambda X: (PT_sp @ X.T).T  # noqa: E731  (b, S)
    else:
        PT = np.ascontiguousarray(Pf.T)
        back = lambda V: V @ PT  # noqa: E731
        fwd = lambda X: X @ Pf  # noqa: E731
    if len(_CACHE) > 8:
        _CACHE.clear()
    _CACHE[key] = (mdp, back, fwd)
    return back, fwd


def soft_vi_occupancy(mdp: TabularMDP, reward: np.ndarray, inverse_temperature: float):
    """For rewards (b, S, A): time-varying soft-VI policies (b, H, S, A) and their rho_sa (b, S, A)."""
    H, S, A, g = int(mdp.horizon), mdp.n_states, mdp.n_actions, mdp.gamma
    back, fwd = _ops(mdp)
    r = float(inverse_temperature) * np.asarray(reward, dtype=np.float64)
    b = r.shape[0]
    pi = np.empty((b, H, S, A))
    with threadpool_limits(1):
        v_next = None
        for t in range(H - 1, -1, -1):
            q = r if v_next is None else r + g * np.asarray(back(v_next)).reshape(b, S, A)
            m = q.max(axis=-1, keepdims=True)
            z = np.exp(q - m)
            zs = z.sum(axis=-1, keepdims=True)
            pi[:, t] = z / zs
            v_next = m[..., 0] + np.log(zs[..., 0])
        d = np.broadcast_to(mdp.start, (b, S)).copy()
        rho = np.zeros((b, S, A))
        w = 1.0
        for t in range(H):
            sa = d[:, :, None] * pi[:, t]
            rho += w * sa
            if t + 1 < H:
                d = np.asarray(fwd(sa.reshape(b, S * A)))
            w *= g
    return pi, rho
