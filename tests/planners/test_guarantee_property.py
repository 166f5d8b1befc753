"""The E_min guarantee over 1000 random MDPs and every anti-reward (MM, MEIR, MM^mix).

A fixed hypothesis seed (``derandomize=True``) keeps it reproducible; the MDPs are small (S <= 6,
A <= 3, H <= 12) so the whole property runs in about a minute. W-1 anti-rewards use a short training
(3 x 10 steps) here; the real constants are tested on their own in test_anti_rewards.py.
"""

from __future__ import annotations

import numpy as np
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
