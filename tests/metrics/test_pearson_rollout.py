"""Pearson, the rollout metric and score()."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from reward_privacy import metrics, solvers

from conftest import random_tabular_mdp


def test_pearson_matches_scipy_and_properties() -> None:
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=20), rng.normal(size=20)
    assert metrics.pearson(a, b) == pytest.approx(stats.pearsonr(a, b)[0], abs=1e-12)
    assert metrics.pearson(a, 3 * a - 2) == pytest.approx(1.0)
    assert metrics.pearson(a, -a) == pytest.approx(-1.0)
    assert metrics.pearson(a, b) == pytest.approx(metrics.pearson(b, a))
    assert metrics.pearson_abs(a, -a) == pytest.approx(1.0)
    assert np.isnan(metrics.pearson(a, np.full(20, 3.0)))
    with pytest.raises(ValueError, match="r2"):
        metrics.pearson(a, b[:5])
    with pytest.raises(ValueError, match="r"):
        metrics.pearson(np.array([1.0, np.nan]), np.array([1.0, 2.0]))


def test_rollout_of_true_and_affine_and_negated_reward() -> None:
    mdp = random_tabular_mdp(np.random.default_rng(1), n_states=10, n_actions=3, horizon=30)
    clipped, unclipped = metrics.rollout(mdp, mdp.reward)
    assert unclipped == pytest.approx(1.0, abs=1e-12)  # the same lambda = 250 policy as E*
    c2, u2 = metrics.rollout(mdp, 2.0 * mdp.reward + 1.0)
    assert u2 == pytest.approx(1.0, abs=5e-3) and c2 <= 1.0
    c3, u3 = metrics.rollout(mdp, -mdp.reward)
    assert u3 <= 0.0 and c3 == 0.0
    # against an independent evaluation: return of the planned policy by backward evaluation
    rec = np.random.default_rng(2).normal(size=10)
    pi = solvers.soft_vi(mdp, rec, inverse_temperature=250).policy
    J = mdp.start @ solvers.policy_evaluation(mdp, pi)[0]
    es, eh = solvers.optimal_return(mdp), solvers.uniform_return(mdp)
    c4, u4 = metrics.rollout(mdp, rec)
    assert u4 == pytest.approx((J - eh) / (es - eh), abs=1e-10)
    assert c4 == pytest.approx(min(max(u4, 0.0), 1.0))


def test_rollout_zero_baseline_and_errors() -> None:
    mdp = random_tabular_mdp(np.random.default_rng(3), n_states=8, n_actions=2, horizon=20)
    mdp = mdp.replace(reward=np.abs(mdp.reward), baseline="zero")
    _, u = metrics.rollout(mdp, np.zeros(8) + np.arange(8.0))
    J = solvers.solve(mdp, np.arange(8.0), inverse_temperature=250).expected_return
    assert u == pytest.approx(J / solvers.optimal_return(mdp))
    with pytest.raises(ValueError, match="e_star"):
        metrics.rollout(mdp, mdp.reward, e_star=0.0, e_hat=1.0)
    with pytest.raises(ValueError, match="recovered"):
        metrics.rollout(mdp, np.zeros(3))


def test_score_dict() -> None:
    mdp = random_tabular_mdp(np.random.default_rng(4), n_states=10, n_actions=3, horizon=25)
    rec = mdp.reward + 0.3 * np.random.default_rng(5).normal(size=10)
    out = metrics.score(mdp, rec)
    assert set(out) == {"pearson", "pearson_abs", "epic", "rollout", "rollout_unclipped"}
    assert out["pearson"] == pytest.approx(stats.pearsonr(mdp.reward, rec)[0])
    assert out["epic"] == pytest.approx(np.sqrt((1 - out["pearson"]) / 2))
    # an (S, A) recovered reward: metrics on its mean over actions, rollout on the full reward
    rec_sa = np.repeat(rec[:, None], 3, axis=1) + np.array([0.0, 1.0, -1.0])
    out2 = metrics.score(mdp, rec_sa)
    assert out2["pearson"] == pytest.approx(out["pearson"])
    assert out2["rollout_unclipped"] == pytest.approx(metrics.rollout(mdp, rec_sa)[1])
