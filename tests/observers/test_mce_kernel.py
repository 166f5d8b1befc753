"""The compiled sparse learner occupancy equals the torch recursion, and fits agree either way."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from reward_privacy import envs
from reward_privacy.observers import mce_paper
from reward_privacy.observers._mce_kernel import SparseLearnerOccupancy


@pytest.mark.parametrize("terms", [None, "H"])
def test_kernel_equals_torch_occupancy(terms):
    mdp = envs.make("frozen_lake_5x5", 0)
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
