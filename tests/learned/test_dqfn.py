"""DQFN: SB3 DQN + functional noise; learns at sigma 0, seeded end to end, any number of actions."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from reward_privacy import envs, solvers
from reward_privacy.baselines import dqfn

from conftest import random_tabular_mdp

# A short budget for the learning test (the paper's run is 2e5 steps; see benchmarks/bench_learned.py).
SHORT = dict(
    total_timesteps=30_000, learning_starts=2_000, target_update_interval=2_000, gamma=0.9,
    learning_rate=5e-4, train_horizon=20, exploration_fraction=0.3, curve_every=3_000,
)
TINY = dict(total_timesteps=1_200, learning_starts=300, target_update_interval=200, train_horizon=25, curve_every=400)


def test_sigma0_learns_frozen_lake_5x5() -> None:
    mdp = envs.make("frozen_lake", 0, size=5)
    res = dqfn.train(mdp, sigma=0.0, seed=0, **SHORT)
    S, A = mdp.n_states, mdp.n_actions
    assert res.policy.shape == (S, A) and set(np.unique(res.policy)) <= {0.0, 1.0}
    np.testing.assert_allclose(res.policy.sum(1), 1.0)
    # exact evaluation, cross-checked by backward policy evaluation
    v0 = solvers.policy_evaluation(mdp, res.policy, stationary=True)[0]
    assert res.expected_return == pytest.approx(float(mdp.start @ v0), rel=1e-10, abs=1e-10)
    assert res.state_occupancy.sum() == pytest.approx(solvers.total_mass(mdp.gamma, mdp.horizon))
    e_star = solvers.optimal_return(mdp)
    assert mdp.baseline == "zero" and res.diagnostics["e_hat"] == 0.0
    assert res.expected_return / e_star > 0.8
    assert res.curve.shape == (10, 2) and res.curve[-1, 0] == SHORT["total_timesteps"]
    assert res.curve[-1, 1] == pytest.approx(res.expected_return)


def test_seeded_end_to_end_and_global_state_untouched() -> None:
    mdp = envs.make("frozen_lake", 0, size=5)
    np.random.seed(123)
    before = np.random.get_state()[1].copy()
    torch_before = torch.random.get_rng_state().clone()
    a = dqfn.train(mdp, sigma=1.0, seed=4, **TINY)
    assert np.array_equal(np.random.get_state()[1], before)
    assert torch.equal(torch.random.get_rng_state(), torch_before)
    b = dqfn.train(mdp, sigma=1.0, seed=4, **TINY)
    assert a.policy.tobytes() == b.policy.tobytes() and a.curve.tobytes() == b.curve.tobytes()
    assert a.diagnostics["n_updates"] == (TINY["total_timesteps"] - TINY["learning_starts"]) // 4


def test_noise_changes_training_and_any_number_of_actions() -> None:
    mdp = random_tabular_mdp(np.random.default_rng(3), n_states=9, n_actions=3, horizon=25)
    base = dqfn.train(mdp, sigma=0.0, seed=1, **TINY)
    noisy = dqfn.train(mdp, sigma=5.0, seed=1, **TINY)
    assert noisy.policy.shape == (9, 3)
    # Same seed, same data stream until learning starts; the huge noise must move the Q-network.
    assert not np.array_equal(base.curve, noisy.curve) or not np.array_equal(base.policy, noisy.policy)


def test_noise_buffer_reset_per_episode_and_state_lookup() -> None:
    mdp = envs.make("frozen_lake", 0, size=5)
    X = mdp.features("rbf50")
    from reward_privacy.baselines.gp_noise import FunctionalNoise
    from reward_privacy.gym import TabularEnv

    model = dqfn.NoisyDQN(
        "MlpPolicy", TabularEnv(mdp, X), noise=FunctionalNoise(1.0, 4, np.random.default_rng(0)),
        features=X, learning_starts=10, seed=0, device="cpu",
    )
    obs = torch.as_tensor(X[[3, 7, 7, 24]], dtype=torch.float32)
    np.testing.assert_array_equal(model._state_index(obs), [3, 7, 7, 24])
    n2, n1 = model._noise_for(obs, obs[:2])
    assert n2.shape == (4, 4) and n1.shape == (2, 4)
    torch.testing.assert_close(n1[0], n2[0])  # the same state in one update gets the same noise
    assert len(model.noise) == 3
    model._episode_num += 1  # an episode ends: a fresh noise function
    n2b, _ = model._noise_for(obs[:1], obs[:1])
    assert len(model.noise) == 1 and not torch.equal(n2b[0], n2[0])


@pytest.mark.parametrize(
    "kw, field",
    [(dict(sigma=-1.0, seed=0), "sigma"), (dict(sigma=0.0, seed=-2), "seed"),
     (dict(sigma=0.0, seed=0, total_timesteps=0), "total_timesteps"),
     (dict(sigma=0.0, seed=0, gamma=1.5), "gamma")],
)
def test_bad_input(kw: dict, field: str) -> None:
    mdp = envs.make("frozen_lake", 0, size=5)
    with pytest.raises(ValueError, match=field):
        dqfn.train(mdp, **kw)
