"""The compiled CSR soft VI and occupancy (``solvers._COMPILED``) give the numpy/scipy loops' bits.

Bit-identity matters downstream: the W-1 anti-reward and chaotic Four Rooms fits are fed by these
solvers, and one ulp there moves |Pearson| by 0.01-0.1.
"""

from __future__ import annotations

import contextlib

import numpy as np
import pytest
import scipy.sparse as sp

from reward_privacy import _csr_kernels, envs, solvers
from reward_privacy.mdp import TabularMDP


@contextlib.contextmanager
def _compiled(flag: bool):
    old = solvers._COMPILED
    solvers._COMPILED = flag
    try:
        yield
    finally:
        solvers._COMPILED = old


def _both(f):
    with _compiled(False):
        a = f()
    with _compiled(True):
        b = f()
    return a, b


def _random_sparse(rng: np.random.Generator, S: int, A: int, H: int, k: int, as_csr: bool) -> TabularMDP:
    P = np.zeros((S, A, S))
    for s in range(S):
        for a in range(A):
            P[s, a, rng.choice(S, size=k, replace=False)] = rng.dirichlet(np.full(k, 0.5))
    P_in = sp.csr_matrix(P.reshape(S * A, S)) if as_csr else P
    return TabularMDP(P_in, rng.normal(size=S), float(rng.choice([0.9, 0.99, 1.0])), H, rng.dirichlet(np.ones(S)))


def _assert_same(mdp: TabularMDP, r: np.ndarray, beta: float, rng: np.random.Generator) -> None:
    assert solvers.transition_ops(mdp).sparse
    a, b = _both(lambda: solvers.soft_vi(mdp, r, inverse_temperature=beta, return_q=True))
    for x, y in ((a.policy, b.policy), (a.V, b.V), (a.Q, b.Q)):
        assert np.array_equal(x, y, equal_nan=True)
    oa, ob = _both(lambda: solvers.occupancy(mdp, a.policy, stationary=False))
    assert np.array_equal(oa.state_action, ob.state_action, equal_nan=True)
    assert np.array_equal(oa.state, ob.state, equal_nan=True)
    pst = rng.dirichlet(np.ones(mdp.n_actions), size=(*a.policy.shape[:-3], mdp.n_states))
    sa, sb = _both(lambda: solvers.occupancy(mdp, pst, stationary=True))
    assert np.array_equal(sa.state_action, sb.state_action, equal_nan=True)


@pytest.mark.parametrize("env,seed", [("frozen_lake_5x5", 0), ("four_rooms_9x9", 11), ("frozen_lake_10x10", 1)])
def test_compiled_path_gives_the_numpy_bits_on_paper_grids(env, seed, rng):
    mdp = envs.make(env, seed)
    S, A = mdp.n_states, mdp.n_actions
    for shape, scale, beta in (((S, A), 1.0, 250.0), ((3, S, A), 30.0, 1.0), ((2, 2, S), 0.01, 250.0)):
        _assert_same(mdp, rng.normal(size=shape) * scale, beta, rng)


@pytest.mark.parametrize("A", [1, 2, 3, 5, 7])
@pytest.mark.parametrize("as_csr", [False, True])
def test_compiled_path_gives_the_numpy_bits_on_random_sparse_mdps(A, as_csr, rng):
    for _ in range(3):
        mdp = _random_sparse(rng, S=int(rng.integers(13, 40)), A=A, H=int(rng.integers(1, 30)), k=3, as_csr=as_csr)
        r = rng.normal(size=(2, mdp.n_states, A)) * 10.0
        r[0, 0, 0] = -np.inf  # never taken (exp(-inf) = 0), or with A = 1 a NaN policy: alike on both paths
        _assert_same(mdp, r, float(rng.choice([1.0, 250.0])), rng)


def test_nan_rewards_propagate_alike(rng):
    mdp = _random_sparse(rng, S=12, A=4, H=6, k=3, as_csr=True)
    r = rng.normal(size=(mdp.n_states, 4))
    r[3, 2] = np.nan
    with np.errstate(invalid="ignore"):
        a, b = _both(lambda: solvers.soft_vi(mdp, r, inverse_temperature=5.0))
    assert np.isnan(a.policy).any()
    assert np.array_equal(a.policy, b.policy, equal_nan=True) and np.array_equal(a.V, b.V, equal_nan=True)


def test_numpy_sums_up_to_seven_terms_in_order_and_eight_pairwise(rng):
    """Why the compiled path stops at A = 7: numpy's ``sum(axis=-1)`` adds up to 7 terms one after the
    other and switches to 8-way pairwise sums at 8 (pinned here: a numpy change would show)."""
    for A, sequential in ((_csr_kernels.MAX_SEQUENTIAL_A, True), (8, False)):
        z = rng.random((2000, A)) * np.exp(rng.normal(size=(2000, A)) * 5)
        acc = np.zeros(2000)
        for a in range(A):
            acc = acc + z[:, a]
        assert np.array_equal(z.sum(axis=-1), acc) == sequential


def test_eight_actions_take_the_numpy_loop(rng, monkeypatch):
    mdp = _random_sparse(rng, S=10, A=8, H=5, k=2, as_csr=True)
    called = []
    monkeypatch.setattr(solvers, "_soft_vi_compiled", lambda *a: called.append(1))
    solvers.soft_vi(mdp, rng.normal(size=(10, 8)))
    assert not called


def _assert_same_soft_vi(mdp: TabularMDP, r: np.ndarray, beta: float) -> None:
    a, b = _both(lambda: solvers.soft_vi(mdp, r, inverse_temperature=beta, return_q=True))
    for x, y in ((a.policy, b.policy), (a.V, b.V), (a.Q, b.Q)):
        assert np.array_equal(x, y, equal_nan=True)


@pytest.mark.parametrize("env,seed,params", [("random_mdp", 9, {}), ("cyber_security", 0, {}),
                                             ("random_mdp", 1, {"n_actions": 4})])
def test_compiled_dense_soft_vi_gives_the_numpy_bits_on_paper_envs(env, seed, params, rng, monkeypatch):
    """On a dense P the soft VI's elementwise steps are compiled and its BLAS product, exp and log stay
    numpy's: the same bits, unbatched (a vector-matrix product) and batched (matrix products)."""
    mdp = envs.make(env, seed, **params)
    assert not solvers.transition_ops(mdp).sparse
    called = []
    real = solvers._soft_vi_compiled
    monkeypatch.setattr(solvers, "_soft_vi_compiled", lambda *a: (called.append(1), real(*a)))
    S, A = mdp.n_states, mdp.n_actions
    for shape, scale, beta in (((S, A), 1.0, 250.0), ((S,), 1.0, 1.0), ((11, S, A), 30.0, 1.0), ((2, 3, S), 0.01, 250.0)):
        _assert_same_soft_vi(mdp, rng.normal(size=shape) * scale, beta)
    assert len(called) == 4


@pytest.mark.parametrize("A", [1, 2, 5, 7])
def test_compiled_dense_soft_vi_gives_the_numpy_bits_on_random_dense_mdps(A, rng):
    for _ in range(3):
        S = int(rng.integers(5, 60))
        P = rng.dirichlet(np.full(S, 0.3), size=(S, A))
        mdp = TabularMDP(P, rng.normal(size=S), float(rng.choice([0.9, 1.0])), int(rng.integers(1, 40)),
                         rng.dirichlet(np.ones(S)))
        assert not solvers.transition_ops(mdp).sparse
        r = rng.normal(size=(3, S, A)) * 10.0
        r[0, 0, 0] = -np.inf
        _assert_same_soft_vi(mdp, r, float(rng.choice([1.0, 250.0])))
    with np.errstate(invalid="ignore"):
        r = rng.normal(size=(S, A))
        r[1, 0] = np.nan
        _assert_same_soft_vi(mdp, r, 5.0)
