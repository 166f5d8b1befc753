"""The compiled sparse learner occupancy equals the torch recursion, and fits agree either way."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from reward_privacy import envs
from reward_privacy.observers import mce_paper
from reward_privacy.observers._mce_kernel import SparseLearnerOccupancy


@pytest.mark.parametrize("env, seed", [("frozen_lake_5x5", 0), ("random_mdp", 9), ("cyber_security", 1)])
@pytest.mark.parametrize("terms", [None, "H"])
def test_kernel_equals_torch_occupancy(terms, env, seed):
    """Successor-list kernel (Frozen Lake) and BLAS kernel (dense Random MDP, Cyber) vs torch."""
    mdp = envs.make(env, seed)
    assert SparseLearnerOccupancy(mdp.P, mdp.start, mdp.gamma, 5).dense == (env != "frozen_lake_5x5")
    H = mdp.horizon
    n = None if terms is None else H
    r = np.random.default_rng(0).normal(scale=2.0, size=(3, mdp.n_states))
    got = SparseLearnerOccupancy(mdp.P, mdp.start, mdp.gamma, H, terms=n)(r)
    want = mce_paper.torch_soft_occupancy(torch.tensor(mdp.P), torch.tensor(mdp.start), torch.tensor(r),
                                          mdp.gamma, H, terms=n).numpy()
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-10)
    mass = sum(mdp.gamma**t for t in range(H + 1 if n is None else H))
    np.testing.assert_allclose(got.sum(axis=1), mass, rtol=1e-12)


def test_fit_with_and_without_kernel_agree():
    mdp = envs.make("four_rooms_9x9", 11)
    rng = np.random.default_rng(1)
    occ = mce_paper.torch_soft_occupancy(torch.tensor(mdp.P), torch.tensor(mdp.start),
                                         torch.tensor(rng.normal(size=(2, mdp.n_states))), mdp.gamma,
                                         mdp.horizon, terms=mdp.horizon).numpy()
    a = mce_paper.fit_batch_info(mdp, occ, seeds=[0, 1], max_iter=15, kernel=True)
    b = mce_paper.fit_batch_info(mdp, occ, seeds=[0, 1], max_iter=15, kernel=False)
    np.testing.assert_allclose(a.rewards, b.rewards, atol=1e-9)
    assert (a.n_iter == b.n_iter).all()


def test_polynomial_exp_and_log_match_numpy_to_a_few_ulp():
    from reward_privacy.observers import _mce_kernel as k

    rng = np.random.default_rng(0)
    x = -np.abs(rng.normal(scale=40.0, size=20000))
    x[:4] = [0.0, -1e-300, -707.9, -0.5 * np.log(2.0)]
    got = np.empty_like(x)
    k._exp_nonpos(x, got)
    np.testing.assert_allclose(got, np.exp(x), rtol=4e-16, atol=0)
    under = np.array([-708.5, -745.0, -1e4, -np.inf])
    k._exp_nonpos(under, out := np.empty(4))
    assert (out == 0.0).all()  # below 3.3e-308 the kernel returns 0 (numpy: subnormal or 0)
    z = np.concatenate([[1.0, np.sqrt(2.0), 2.0, 4.0, 15.0], 1.0 + 14.0 * rng.random(20000)])
    k._log_1_to_a(z, lz := np.empty_like(z))
    np.testing.assert_allclose(lz, np.log(z), rtol=0, atol=1e-15)
    assert lz[0] == 0.0


@pytest.mark.parametrize("env, seed", [("four_rooms_13x13", 43), ("frozen_lake_10x10", 0)])
def test_unrolled_kernel_equals_generic_kernel(env, seed):
    """The K=4 unrolled kernel (padded successors, sink rows, reached states only) vs the generic one."""
    from reward_privacy.observers import _mce_kernel as k

    mdp = envs.make(env, seed)
    occ = k.SparseLearnerOccupancy(mdp.P, mdp.start, mdp.gamma, 60)
    assert occ.nxt.shape[1] == 4
    r = np.random.default_rng(2).normal(scale=3.0, size=(5, mdp.n_states))
    got = occ(r)
    rT = np.ascontiguousarray(r[:, occ.live].T)
    want = np.empty((occ.S, 5))
    pi = np.empty((occ.H, occ.S, occ.A, 5))
    k._occupancy_kernel(np.where(occ.nxt >= occ.S, 0, occ.nxt), occ.prob, rT, occ.start, occ.gamma, occ.H,
                        occ.terms, occ.A, pi, want)
    np.testing.assert_array_equal(got[:, occ.live], want.T)  # the same operations in the same order
    assert (got[:, ~occ.live] == 0).all()
