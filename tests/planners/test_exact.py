"""The exact Lagrangian MM solver against HiGHS, against its own mixture, and against the bisection."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reward_privacy import anti_rewards, envs, planners, solvers
from reward_privacy.planners import exact, lp
from tests.conftest import random_tabular_mdp


def _instance(seed: int, S: int, A: int, H: int, gamma: float):
    mdp = random_tabular_mdp(np.random.default_rng(seed), n_states=S, n_actions=A, horizon=H, gamma=gamma)
    r_minus = np.random.default_rng(seed + 1).normal(size=(S, A))
    return mdp, r_minus


@settings(max_examples=60, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 2), S=st.integers(2, 6), A=st.integers(2, 3), H=st.integers(1, 8),
       gamma=st.sampled_from([0.5, 0.9, 1.0]), frac=st.floats(0.0, 1.0))
def test_exact_matches_highs_and_its_mixture(seed, S, A, H, gamma, frac):
    mdp, rm = _instance(seed, S, A, H, gamma)
    E_max = float(mdp.start @ solvers.hard_vi(mdp).V[0])
    E0, _ = exact.anti_optimum(mdp, rm)
    e_min = min(E0, E_max) - 0.2 * abs(E_max - E0) + frac * (E_max - min(E0, E_max) + 0.2 * abs(E_max - E0))
    e_min = min(e_min, E_max)
    res = exact.solve(mdp, rm, [e_min])
    ref = lp.solve_finite(mdp, rm, e_min)
    scale = max(1.0, abs(ref.objective))
    assert res.objective[0] == pytest.approx(ref.objective, abs=1e-7 * scale)
    assert -1e-8 * scale <= res.certificate[0] <= 1e-8 * scale
    rho = exact.mixture_occupancy(mdp, rm, res, 0)
    E = float(np.sum(rho * mdp.reward_sa))
    assert E >= e_min - 1e-9 * max(1.0, abs(e_min))
    assert float(np.sum(rho * rm)) == pytest.approx(res.objective[0], abs=1e-9 * scale)
    if res.lam[0] > 0:  # an active constraint is met with equality
        assert E == pytest.approx(e_min, abs=1e-9 * max(1.0, abs(e_min)))


def test_markov_policy_has_the_mixture_occupancy():
    mdp, rm = _instance(3, 5, 3, 7, 0.9)
    E_max = float(mdp.start @ solvers.hard_vi(mdp).V[0])
    res = exact.solve(mdp, rm, [0.5 * (exact.anti_optimum(mdp, rm)[0] + E_max)])
    lo, hi, w = exact.policies(mdp, rm, res, 0)
    assert 0.0 < w < 1.0  # a genuine mixture at this point
    pi = exact.markov_policy(mdp, lo, hi, w)
    rho = solvers.occupancy(mdp, pi, stationary=False).state_action
    np.testing.assert_allclose(rho, exact.mixture_occupancy(mdp, rm, res, 0), atol=1e-12)


def test_slack_and_infeasible_points():
    mdp, rm = _instance(7, 4, 2, 5, 0.9)
    E0, O0 = exact.anti_optimum(mdp, rm)
    res = exact.solve(mdp, rm, [E0 - 1.0])
    assert res.lam[0] == 0.0 and res.slack[0] == pytest.approx(1.0) and res.objective[0] == pytest.approx(O0)
    E_max = float(mdp.start @ solvers.hard_vi(mdp).V[0])
    with pytest.raises(ValueError, match=r"e_min: .*above the largest achievable return"):
        exact.solve(mdp, rm, [E_max + 1.0])
    with pytest.raises(ValueError, match="r_minus"):
        exact.solve(mdp, rm[:, :1], [E0])


@pytest.mark.parametrize("env,seed", [("frozen_lake_5x5", 0), ("cyber_security", 1)])
def test_bisection_gap_is_small_and_signed(env, seed):
    """The authors' bisection (soft planner, stationary projection) against the exact optimum: the gap is
    >= 0 wherever the plan meets E_min, and only a shortfall lets a plan beat the optimum."""
    mdp = envs.make(env, seed)
    ref = planners.reference(mdp)
    anti = anti_rewards.make("tau_kl", mdp, ref, rng=seed)
    out = planners.plan_grid(mdp, "mm", planners.constraint_grid(ref, [0.2, 0.5, 0.8, 1.0]), ref=ref,
                             anti_reward=anti, enforce_constraint=False, skip_check="none")
    for res in out:
        d = res.diagnostics
        span = d["objective_span"]
        assert span > 0
        assert d["exact_gap"] == pytest.approx(d["exact_objective"] - d["objective"])
        if d["constraint_slack"] >= 0:
            assert d["exact_gap"] >= -1e-7 * span
        assert d["exact_gap_norm"] <= 0.05  # the soft planner at 250 is near-optimal


def test_method_exact_is_a_planner():
    mdp = envs.make("frozen_lake_5x5", 0)
    ref = planners.reference(mdp)
    e = planners.constraint_grid(ref, [0.3, 0.9])
    ex = planners.plan_grid(mdp, "mm", e, ref=ref, anti_reward="tau_kl", method="exact")
    bi = planners.plan_grid(mdp, "mm", e, ref=ref, anti_reward="tau_kl")
    anti = anti_rewards.make("tau_kl", mdp, ref, rng=0)
    for x, b in zip(ex, bi):
        assert x.expected_return >= x.e_min - 1e-9
        assert x.diagnostics["objective"] == pytest.approx(x.diagnostics["exact_objective"], rel=1e-9)
        # no plan with return >= E beats the exact optimum at E (the bisection may sit 1e-4 below E_min)
        at_b = exact.solve(mdp, anti.reward, [min(b.expected_return, b.e_min)])
        assert at_b.objective[0] >= b.diagnostics["objective"] - 1e-9


def test_e_min_below_e_minus_is_slack_not_an_error():
    """The anti-reward's own optimum answers an E_min below its E- (the constraint is slack)."""
    mdp = envs.make("frozen_lake_5x5", 3)
    ref = planners.reference(mdp)
    anti = anti_rewards.make("tau_kl", mdp, ref, rng=3)
    res = planners.plan(mdp, "mm", e_min=anti.e_minus - 1.0, ref=ref, anti_reward=anti, skip_check="none")
    assert res.diagnostics["below_e_minus"] == 1
    assert res.diagnostics["constraint_slack"] > 0.5
    assert res.lam < 1e-100  # saturated at lambda -> 0, as the authors' bisection
    assert res.diagnostics["exact_gap_norm"] == pytest.approx(0.0, abs=1e-3)
