"""Anti-rewards: Table 2 as code, the constants, seeding."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from reward_privacy import anti_rewards, planners, solvers
from tests.conftest import random_tabular_mdp


@pytest.fixture(scope="module")
def mdp_ref():
    mdp = random_tabular_mdp(np.random.default_rng(5), n_states=6, n_actions=3, horizon=12)
    return mdp, planners.reference(mdp)


@pytest.mark.parametrize("name", anti_rewards.F_DIVERGENCES)
def test_table2_closed_form_maximises_variational_objective(name):
    """E_{rho-}[phi(r)] - E_{rho*}[r] is maximised by r = g_f(rho-/rho*): perturbations lower it, and a
    1-D numerical maximiser per entry finds the same value."""
    rng = np.random.default_rng(1)
    rho_m, rho_s = rng.uniform(0.05, 2.0, 20), rng.uniform(0.05, 2.0, 20)
    r = anti_rewards.g_f(name, rho_m / rho_s)
    best = anti_rewards.variational_objective(name, r, rho_m, rho_s)
    assert np.isfinite(best)
    for _ in range(200):
        d = rng.normal(0, rng.choice([1e-3, 1e-1, 1.0]), r.shape)
        if name == "total_variation":
            d = np.clip(r + d, -0.5, 0.5) - r  # stay in phi's domain |u| <= 1/2
        assert anti_rewards.variational_objective(name, r + d, rho_m, rho_s) <= best + 1e-12
    if name != "total_variation":
        for i in range(5):
            f = lambda u: -(rho_m[i] * anti_rewards.PHI[name](np.array(u)) - rho_s[i] * u)  # noqa: E731
            dom = {"forward_kl": 0.0, "jensen_shannon": -np.log(2.0), "hellinger": -1.0}.get(name, -np.inf)
            opt = minimize_scalar(f, bounds=(max(r[i] - 3, dom + 1e-9), r[i] + 3), method="bounded",
                                  options={"xatol": 1e-10})
            assert opt.x == pytest.approx(r[i], abs=1e-4)


def test_paper_tv_form_is_not_the_maximiser():
    """The paper's printed TV anti-reward 1 - sign(1 - rho*/rho-) leaves phi's domain / is worse."""
    rng = np.random.default_rng(2)
    rho_m, rho_s = rng.uniform(0.05, 2.0, 20), rng.uniform(0.05, 2.0, 20)
    code = anti_rewards.g_f("total_variation", rho_m / rho_s)
    paper = 1.0 - np.sign(1.0 - rho_s / rho_m)
    assert anti_rewards.variational_objective("total_variation", code, rho_m, rho_s) > \
        anti_rewards.variational_objective("total_variation", np.clip(paper, -0.5, 0.5), rho_m, rho_s)


def test_tau_kl_formula_and_e_minus(mdp_ref):
    mdp, ref = mdp_ref
    a = anti_rewards.make("tau_kl", mdp, ref, rng=0)
    np.testing.assert_allclose(a.reward, -np.log(ref.pi_stoch + 1e-8))
    e = solvers.solve(mdp, a.reward).expected_return
    assert a.e_minus == pytest.approx(e)
    assert "e_minus_authors_rho" in a.diagnostics


@pytest.mark.parametrize("name", anti_rewards.F_DIVERGENCES)
def test_f_div_unit_norm_and_algorithm2(mdp_ref, name):
    mdp, ref = mdp_ref
    a = anti_rewards.make(name, mdp, ref, rng=0)
    assert a.reward.shape == (mdp.n_states, mdp.n_actions)
    assert np.linalg.norm(a.reward) == pytest.approx(1.0)
    # Independent re-run of Algorithm 2 for 3 passes gives the reward direction of n_passes=3.
    x = solvers.occupancy(mdp, solvers.uniform_policy(mdp), stationary=True).state_action
    for _ in range(3):
        r = anti_rewards.g_f(name, (x + 1e-8) / (ref.rho_stoch_sa + 1e-8))
        x = solvers.solve(mdp, r).state_action_occupancy
    a3 = anti_rewards.f_divergence(mdp, ref, name, n_passes=3)
    np.testing.assert_allclose(a3.reward, r / np.linalg.norm(r), atol=1e-12)
    assert a3.e_minus == pytest.approx(solvers.expected_return(x, mdp.reward_sa))


def test_w1_real_constants_small_mdp(mdp_ref):
    """The authors' constants (51 x 150 Adam steps, lr 0.1, L2 norm 10) on a 6-state MDP; seeded."""
    mdp, ref = mdp_ref
    a = anti_rewards.make("w1_linear", mdp, ref, rng=np.random.default_rng(3))
    assert a.diagnostics["n_outer"] == 51 and a.diagnostics["n_inner"] == 150
    assert np.linalg.norm(a.reward[:, 0]) == pytest.approx(10.0)
    assert np.all(a.reward == a.reward[:, :1])  # state-only
    # The trained anti-reward steers away from the optimum: its soft-optimal policy earns less than E*.
    assert a.e_minus < ref.e_star
    assert a.diagnostics["retries"] <= 10


def test_w1_seeded_and_action_encoding(mdp_ref):
    mdp, ref = mdp_ref
    kw = dict(n_outer=3, n_inner=10)
    a = anti_rewards.make("w1_nn", mdp, ref, rng=np.random.default_rng(7), action_encoding=True, **kw)
    b = anti_rewards.make("w1_nn", mdp, ref, rng=np.random.default_rng(7), action_encoding=True, **kw)
    c = anti_rewards.make("w1_nn", mdp, ref, rng=np.random.default_rng(8), action_encoding=True, **kw)
    np.testing.assert_array_equal(a.reward, b.reward)
    assert not np.allclose(a.reward, c.reward)
    assert np.linalg.norm(a.reward) == pytest.approx(10.0)
    assert not np.all(a.reward == a.reward[:, :1])  # genuinely state-action


def test_unknown_name_is_value_error(mdp_ref):
    mdp, ref = mdp_ref
    with pytest.raises(ValueError, match="unknown"):
        anti_rewards.make("kl", mdp, ref, rng=0)
