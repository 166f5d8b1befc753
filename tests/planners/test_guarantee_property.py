"""The E_min guarantee over 1000 random MDPs and every anti-reward (MM, MEIR, MM^mix).

A fixed hypothesis seed (``derandomize=True``) keeps it reproducible; the MDPs are small (S <= 6,
A <= 3, H <= 12) so the whole property runs in about a minute. W-1 anti-rewards use a short training
(3 x 10 steps) here; the real constants are tested on their own in test_anti_rewards.py.

The second test measures the authors' output (``enforce_constraint=False``, the paper profile), which
carries no guarantee, on 150 seeded random MDPs x the 11-point grid (about 10 s).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reward_privacy import anti_rewards, planners, solvers
from tests.conftest import random_tabular_mdp

CHEAP_W1 = dict(n_outer=3, n_inner=10)
TOL = 1e-4


def _own_return(mdp, res) -> float:
    """The returned policy's return, evaluated independently of the planner (backward evaluation)."""
    V = solvers.policy_evaluation(mdp, res.policy, stationary=res.policy.ndim == 2)
    return float(mdp.start @ V[0])


@settings(max_examples=1000, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(seed=st.integers(0, 2**31 - 1), S=st.integers(2, 6), A=st.integers(2, 3), H=st.integers(2, 12),
       gamma=st.sampled_from([0.5, 0.9, 0.99, 1.0]), density=st.sampled_from([1.0, 0.6]),
       frac=st.floats(0.0, 1.0), name=st.sampled_from(anti_rewards.NAMES))
def test_every_private_policy_earns_e_min(seed, S, A, H, gamma, density, frac, name):
    mdp = random_tabular_mdp(np.random.default_rng(seed), n_states=S, n_actions=A, horizon=H, gamma=gamma,
                             density=density)
    ref = planners.reference(mdp)
    me = planners.plan(mdp, "meir", e_min=ref.e_hat + (ref.e_star - ref.e_hat) * frac, ref=ref)
    assert me.expected_return >= me.e_min - TOL
    assert _own_return(mdp, me) >= me.e_min - TOL
    params = CHEAP_W1 if name.startswith("w1") else {}
    anti = anti_rewards.make(name, mdp, ref, rng=seed, **params)
    if anti.e_minus > ref.e_hat:  # the authors' skip rule: not a deceptive anti-reward for this MDP
        return
    lo = max(anti.e_minus, ref.e_hat)
    e_min = lo + (ref.e_star - lo) * frac
    mm = planners.plan(mdp, "mm", e_min=e_min, ref=ref, anti_reward=anti)
    assert mm.expected_return >= e_min - TOL
    assert _own_return(mdp, mm) >= e_min - TOL
    if name.startswith("w1"):
        antis = [anti_rewards.make(name, mdp, ref, rng=g, **params) for g in planners.mm_mix.mode_rngs(seed, 2)]
        if max(a.e_minus for a in antis) > min(e_min, ref.e_hat):
            return  # a mode is not deceptive, or its E- lies above this E_min
        mix = planners.plan(mdp, "mm_mix", e_min=e_min, ref=ref, anti_reward=name, n_modes=2, seed=seed,
                            anti_params=params)
        assert mix.expected_return >= e_min - TOL
        assert all(m.expected_return >= e_min - TOL for m in mix.modes)


# ------------------------------------------------ the authors' output (enforce_constraint=False)
N_AUTHORS_MDPS = 150
F_DIVS_AND_KL = tuple(n for n in anti_rewards.NAMES if not n.startswith("w1"))  # W-1: the property above
# Max normalised shortfall over seeds 0-149: measured 0.725 (1574 of 1606 points short by > 1e-4). Not a
# general bound: over seeds 0-999 it reaches 12.1 where E* - E_hat ~ 4e-5 (benchmarks/bench_guarantee.py).
AUTHORS_SHORTFALL_BOUND = 1.0


def authors_case(seed: int):
    """Seeded random MDP of the property's family (S 2-6, A 2-3, H 2-12) and an anti-reward name."""
    rng = np.random.default_rng(seed)
    S, A, H = int(rng.integers(2, 7)), int(rng.integers(2, 4)), int(rng.integers(2, 13))
    gamma, density = float(rng.choice([0.5, 0.9, 0.99, 1.0])), float(rng.choice([1.0, 0.6]))
    mdp = random_tabular_mdp(rng, n_states=S, n_actions=A, horizon=H, gamma=gamma, density=density)
    return mdp, F_DIVS_AND_KL[seed % len(F_DIVS_AND_KL)]


def test_authors_stationary_output_shortfall_is_measured_and_bounded():
    """plan_grid(..., enforce_constraint=False) (the paper profile) on seeded random MDPs x the 11-point grid.

    Facts that must hold at every point: the output is the authors' ``get_pi`` of the searched time-varying
    occupancy (recomputed here from lambda); its reported return is its own (backward evaluation); where
    the search converged the time-varying searched policy meets E_min within the search tolerance 1e-4;
    the normalised shortfall (E_min - E)/(E* - E_hat) stays below AUTHORS_SHORTFALL_BOUND; the repaired
    path (enforce_constraint=True) never falls short beyond 1e-4. And the authors' step does fall short on
    some points (else this measurement would measure nothing). Rates: benchmarks/bench_guarantee.py.
    """
    n_points = n_short = 0
    worst = 0.0
    for seed in range(N_AUTHORS_MDPS):
        mdp, name = authors_case(seed)
        ref = planners.reference(mdp)
        if ref.e_star - ref.e_hat < 1e-6:  # the reward barely depends on the policy: nothing to normalise by
            continue
        anti = anti_rewards.make(name, mdp, ref, rng=seed)
        grid = planners.constraint_grid(ref)
        # exact_gap=False: the gap to the exact optimum is not what is measured here (and costs a DP per point)
        kw = dict(ref=ref, anti_reward=anti, seed=seed, exact_gap=False)
        try:
            authors = planners.plan_grid(mdp, "mm", grid, enforce_constraint=False, **kw)
        except planners.SeedSkipped:  # the skip rule: not a deceptive anti-reward for this MDP
            continue
        repaired = planners.plan_grid(mdp, "mm", grid, enforce_constraint=True, **kw)
        for e_min, a, r in zip(grid, authors, repaired):
            pi_tv = solvers.soft_vi(mdp, a.lam * mdp.reward_sa + anti.reward, inverse_temperature=250.0).policy
            rho_tv = solvers.occupancy(mdp, pi_tv, stationary=False).state_action
            np.testing.assert_allclose(a.policy, solvers.policy_from_occupancy(rho_tv), atol=1e-9)
            assert a.expected_return == pytest.approx(_own_return(mdp, a), abs=1e-9)
            if a.diagnostics["converged"]:
                e_tv = float(mdp.start @ solvers.policy_evaluation(mdp, pi_tv, stationary=False)[0])
                assert e_tv >= e_min - TOL, (seed, e_min, e_tv)
            shortfall = (e_min - a.expected_return) / (ref.e_star - ref.e_hat)
            assert shortfall <= AUTHORS_SHORTFALL_BOUND, (seed, e_min, shortfall)
            worst = max(worst, shortfall)
            n_short += bool(e_min - a.expected_return > TOL)
            assert _own_return(mdp, r) >= e_min - TOL, (seed, e_min, r.diagnostics)
            n_points += 1
    assert n_points >= 10 * N_AUTHORS_MDPS * 0.9  # few MDPs skipped
    assert n_short > 0 and worst > 0.1, (n_short, worst)
    print(f"authors' output: {n_short}/{n_points} points short by > {TOL}; max normalised shortfall {worst:.3f}")
