"""The CSR transition path of the solvers (sparse P, as in the grid worlds) equals a dense einsum."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import logsumexp

from reward_privacy import solvers
from reward_privacy.mdp import TabularMDP


def _sparse_mdp(rng: np.random.Generator, S: int = 30, A: int = 4, H: int = 25) -> TabularMDP:
    P = np.zeros((S, A, S))
    for s in range(S):
        for a in range(A):
            nxt = rng.choice(S, size=3, replace=False)
            P[s, a, nxt] = rng.dirichlet(np.ones(3))
    return TabularMDP(P, rng.uniform(-1, 1, S), 0.95, H, np.full(S, 1.0 / S))


def _dense_soft_vi(mdp: TabularMDP, r_sa: np.ndarray, beta: float) -> np.ndarray:
    H, S, A = mdp.horizon, mdp.n_states, mdp.n_actions
    pi = np.empty((H, S, A))
    v = np.zeros(S)
    for t in range(H - 1, -1, -1):
        q = beta * r_sa + (mdp.gamma * np.einsum("sat,t->sa", mdp.P, v) if t < H - 1 else 0.0)
        v = logsumexp(q, axis=1)
        pi[t] = np.exp(q - v[:, None])
    return pi


def test_sparse_path_is_used_and_matches_dense(rng):
    mdp = _sparse_mdp(rng)
    assert solvers.transition_ops(mdp).sparse
    r = rng.uniform(-1, 1, (3, mdp.n_states, mdp.n_actions))
    pi = solvers.soft_vi(mdp, r, inverse_temperature=7.0).policy
    for b in range(3):
        np.testing.assert_allclose(pi[b], _dense_soft_vi(mdp, r[b], 7.0), atol=1e-12)
    occ = solvers.occupancy(mdp, pi, stationary=False)
    dense = mdp.replace(P=mdp.P + 0.0)  # a new object: same arrays, so the same (sparse) ops
    d = np.broadcast_to(mdp.start, (3, mdp.n_states)).copy()
    rho = np.zeros_like(r)
    for t in range(mdp.horizon):
        sa = d[:, :, None] * pi[:, t]
        rho += mdp.gamma**t * sa
        d = np.einsum("bsa,sat->bt", sa, mdp.P)
    np.testing.assert_allclose(occ.state_action, rho, atol=1e-12)
    assert solvers.transition_ops(dense) is not solvers.transition_ops(mdp)


@pytest.mark.parametrize("batch", [(), (2,), (2, 3)])
def test_backup_and_push_any_batch(rng, batch):
    mdp = _sparse_mdp(rng, S=12, A=3, H=4)
    ops = solvers.transition_ops(mdp)
    V = rng.random((*batch, 12))
    X = rng.random((*batch, 36))
    np.testing.assert_allclose(ops.backup(V), np.einsum("sat,...t->...sa", mdp.P, V).reshape(*batch, 36))
    np.testing.assert_allclose(ops.push(X), np.einsum("...sa,sat->...t", X.reshape(*batch, 12, 3), mdp.P))
