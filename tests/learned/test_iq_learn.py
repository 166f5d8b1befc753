"""IQ-Learn observer: recovers a reward whose optimal policy imitates the expert; seeded; batched = single."""

from __future__ import annotations

import numpy as np
import pytest

from reward_privacy import solvers
from reward_privacy.observers import iq_learn
from reward_privacy.rollout import sample_trajectories

from .helpers import grid_mdp, normalised_rollout


@pytest.fixture(scope="module")
def mdp():
    return grid_mdp()


def test_many_demos_of_soft_optimal_expert(mdp) -> None:
    # The expert IQ-Learn models: discounted soft-optimal for the true reward (inverse temperature 20).
    _, _, pi = solvers.soft_vi_discounted(mdp, inverse_temperature=20.0)
    tr = sample_trajectories(mdp, pi, 200, np.random.default_rng(1))
    for model in ("mlp", "tabular"):
        res = iq_learn.fit(mdp, tr, seed=0, model=model)
        assert res.reward.shape == (25, 4) and res.state_reward.shape == (25,)
        np.testing.assert_allclose(res.state_reward, res.reward.mean(axis=1))
        assert normalised_rollout(mdp, res.reward) >= 0.9, model


def test_ten_demos_of_meir_policy(mdp) -> None:
    # MEIR-like: finite-horizon soft VI on lambda R at a moderate lambda (time-varying policy).
    lam = 5.0
    pi = solvers.soft_vi(mdp, inverse_temperature=lam).policy  # (H, S, A)
    e_pi = solvers.expected_return(solvers.occupancy(mdp, pi).state_action, mdp.reward_sa)
    assert e_pi > 0.5 * solvers.optimal_return(mdp)  # the expert itself is good
    tr = sample_trajectories(mdp, pi, 10, np.random.default_rng(2))
    assert tr.states.shape == (10, mdp.horizon + 1)
    res = iq_learn.fit(mdp, tr, seed=3)
    assert normalised_rollout(mdp, res.reward) >= 0.8


def test_negative_control_expert_of_minus_r(mdp) -> None:
    # Demonstrations of an expert for -R must NOT yield a reward that is good for R.
    _, _, pi = solvers.soft_vi_discounted(mdp, -mdp.reward, inverse_temperature=20.0)
    tr = sample_trajectories(mdp, pi, 10, np.random.default_rng(4))
    res = iq_learn.fit(mdp, tr, seed=0)
    assert normalised_rollout(mdp, res.reward) < 0.2


def test_recovered_reward_is_q_minus_gamma_pv(mdp) -> None:
    # The reward is an inverse Bellman map of some Q: with V = alpha lse(Q/alpha), r + gamma P V = Q,
    # so the soft VI of r at the same temperature reproduces Q's policy; check via a tabular fit:
    # Q = r + gamma P V must have a fixed point equal to the discounted soft VI of r / alpha.
    tr = sample_trajectories(mdp, solvers.uniform_policy(mdp), 10, np.random.default_rng(5))
    res = iq_learn.fit(mdp, tr, seed=0, model="tabular", n_updates=200)
    alpha = res.diagnostics["alpha"]
    V, Q, _ = solvers.soft_vi_discounted(mdp, res.reward, inverse_temperature=1.0 / alpha)
    # Q from soft VI (units r/alpha) times alpha is a Q with r = Q - gamma P alpha lse(Q/alpha): unique.
    Qa = alpha * Q
    Va = alpha * V
    np.testing.assert_allclose(Qa - mdp.gamma * np.einsum("sat,t->sa", mdp.P, Va), res.reward, atol=1e-8)


def test_seeded_and_batched_equals_single(mdp) -> None:
    pi = solvers.soft_vi(mdp, inverse_temperature=5.0).policy
    trs = [sample_trajectories(mdp, pi, 10, np.random.default_rng(10 + i)) for i in range(3)]
    a = iq_learn.fit(mdp, trs[1], seed=7, n_updates=300)
    b = iq_learn.fit(mdp, trs[1], seed=7, n_updates=300)
    assert a.reward.tobytes() == b.reward.tobytes()
    c = iq_learn.fit(mdp, trs[1], seed=8, n_updates=300)
    assert not np.allclose(a.reward, c.reward)
    batch = iq_learn.fit_batch(mdp, trs, [5, 7, 9], n_updates=300)
    assert [r.diagnostics["seed"] for r in batch] == [5, 7, 9]
    np.testing.assert_allclose(batch[1].reward, a.reward, rtol=1e-4, atol=1e-5)
    assert batch[0].name == "iq_learn"


def test_bad_input(mdp) -> None:
    tr = sample_trajectories(mdp, solvers.uniform_policy(mdp), 2, np.random.default_rng(0))
    with pytest.raises(ValueError, match="model"):
        iq_learn.fit(mdp, tr, model="cnn")
    with pytest.raises(ValueError, match="alpha"):
        iq_learn.fit(mdp, tr, alpha=0.0)
    with pytest.raises(ValueError, match="trajectories"):
        iq_learn.fit(mdp, None)
    with pytest.raises(ValueError, match="seeds"):
        iq_learn.fit_batch(mdp, [tr, tr], [0])
