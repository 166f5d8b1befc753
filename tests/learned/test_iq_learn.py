"""IQ-Learn observer: recovers a reward whose optimal policy imitates the expert; seeded; batched = single."""

from __future__ import annotations

import numpy as np
import pytest

from reward_privacy import solvers
from reward_privacy.observers import iq_learn
from reward_privacy.rollout import Trajectories, sample_trajectories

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


def _soft_policy(mdp, reward: np.ndarray, alpha: float) -> np.ndarray:
    """The discounted soft-optimal policy (S, A) of ``reward`` at temperature ``alpha`` (IQ-Learn's policy class)."""
    return solvers.soft_vi_discounted(mdp, reward, inverse_temperature=1.0 / alpha)[2]


def _chi2_objective(mdp, reward: np.ndarray, alpha: float, tr) -> float:
    """IQ-Learn's full-batch chi^2 loss on the demonstrations, for the soft Q whose inverse Bellman map is
    ``reward`` (Q = alpha * soft-VI Q of reward/alpha; d = 0 on every transition)."""
    V, Q, _ = solvers.soft_vi_discounted(mdp, reward, inverse_temperature=1.0 / alpha)
    Q, V = alpha * Q, alpha * V
    s, a, s2 = tr.states[:, :-1].ravel(), tr.actions.ravel(), tr.states[:, 1:].ravel()
    y = mdp.gamma * V[s2]
    td = Q[s, a] - y
    return float(-td.mean() + (V[s] - y).mean() + (td**2).mean() / (4.0 * alpha))


def test_recovered_reward_reproduces_the_expert_policy(mdp) -> None:
    # The expert IQ-Learn's model assumes: discounted soft-optimal at temperature alpha = 1/20 (the default
    # alpha 0.05). With 50 demonstrations the recovered reward's soft-optimal policy must be close to the
    # expert's on the visited states; the control (same states, actions shuffled across all steps, so
    # the action marginal is kept but the state-action link is broken) must not be.
    alpha = 0.05
    _, _, expert = solvers.soft_vi_discounted(mdp, inverse_temperature=1.0 / alpha)
    tr = sample_trajectories(mdp, expert, 50, np.random.default_rng(1))
    shuffled = np.random.default_rng(0).permutation(tr.actions.ravel()).reshape(tr.actions.shape)
    control = Trajectories(tr.states, shuffled)
    w = np.bincount(tr.states[:, :-1].ravel(), minlength=mdp.n_states).astype(float)  # visits (S,)
    seen = w > 0

    def tv(pi: np.ndarray) -> float:  # visit-weighted total variation to the expert
        return float(w @ (0.5 * np.abs(pi - expert).sum(axis=1)) / w.sum())

    fit = iq_learn.fit(mdp, tr, seed=0, model="tabular")
    ctl = iq_learn.fit(mdp, control, seed=0, model="tabular")
    pi_fit, pi_ctl = _soft_policy(mdp, fit.reward, alpha), _soft_policy(mdp, ctl.reward, alpha)
    tv_fit, tv_ctl, tv_uniform = tv(pi_fit), tv(pi_ctl), tv(solvers.uniform_policy(mdp))
    assert tv_uniform > 0.4  # the expert is far from uniform: the check has room to fail
    assert tv_fit <= 0.06, (tv_fit, tv_ctl)  # measured 0.02
    assert tv_fit <= 0.5 * tv_ctl, (tv_fit, tv_ctl)  # measured control 0.13
    agree_fit = np.mean(pi_fit[seen].argmax(1) == expert[seen].argmax(1))
    agree_ctl = np.mean(pi_ctl[seen].argmax(1) == expert[seen].argmax(1))
    assert agree_fit >= 0.8 and agree_ctl <= 0.6, (agree_fit, agree_ctl)  # measured 0.88 / 0.42
    # The fit lowers its own objective, evaluated here on all the demonstrations from the returned reward:
    # well below the tabular init (Q = 0, i.e. the reward -gamma alpha log A everywhere).
    q0_reward = np.full((mdp.n_states, mdp.n_actions), -mdp.gamma * alpha * np.log(mdp.n_actions))
    l_fit, l_init = _chi2_objective(mdp, fit.reward, alpha, tr), _chi2_objective(mdp, q0_reward, alpha, tr)
    assert l_init == pytest.approx(alpha * np.log(4) + (mdp.gamma * alpha * np.log(4)) ** 2 / (4 * alpha))
    assert l_fit <= 0.6 * l_init, (l_fit, l_init)  # measured 0.030 vs 0.069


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
