"""The exact Lagrangian MM solver on infinite-horizon discounted MDPs (stationary policies, policy
iteration) against HiGHS' occupancy LP, against a brute-force enumeration of deterministic policies, and
against its own KKT conditions; plus the exact discounted policy iteration / evaluation in ``solvers``."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reward_privacy import solvers
from reward_privacy.mdp import TabularMDP
from reward_privacy.planners import exact, lp
from tests.conftest import random_tabular_mdp


def _instance(seed: int, S: int, A: int, gamma: float, density: float = 1.0):
    mdp = random_tabular_mdp(np.random.default_rng(seed), n_states=S, n_actions=A, horizon=None, gamma=gamma,
                             density=density, state_reward=bool(seed % 2))
    r_minus = np.random.default_rng(seed + 1).normal(size=(S, A))
    return mdp, r_minus


def _e_min(mdp: TabularMDP, rm: np.ndarray, frac: float) -> float:
    """A constraint from 20% below the anti-reward's own return E- up to E* (frac in [0, 1])."""
    E_max = exact.max_return(mdp)
    E0 = min(exact.anti_optimum(mdp, rm)[0], E_max)
    lo = E0 - 0.2 * abs(E_max - E0)
    return min(lo + frac * (E_max - lo), E_max)


def _enumerate(mdp: TabularMDP, rm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(E[p], O[p])`` of every deterministic stationary policy p (A^S of them), by a dense linear solve."""
    S, A = mdp.n_states, mdp.n_actions
    Es, Os = [], []
    for acts in itertools.product(range(A), repeat=S):
        Ppi = mdp.P[np.arange(S), list(acts)]
        M = np.eye(S) - mdp.gamma * Ppi
        Es.append(mdp.start @ np.linalg.solve(M, mdp.reward_sa[np.arange(S), list(acts)]))
        Os.append(mdp.start @ np.linalg.solve(M, rm[np.arange(S), list(acts)]))
    return np.array(Es), np.array(Os)


def _brute_force(E: np.ndarray, O: np.ndarray, e_min: float) -> float:
    """``max E_mix[r-]`` over mixtures of at most two deterministic policies with ``E_mix >= e_min`` (the
    discounted occupancy polytope's vertices are deterministic policies, so this is the LP optimum)."""
    ok = E >= e_min - 1e-12 * max(1.0, abs(e_min))  # E* itself, within round-off
    best = float(np.max(O[ok])) if ok.any() else -np.inf
    for i, j in itertools.product(np.flatnonzero(E < e_min), np.flatnonzero(E > e_min)):
        w = (E[j] - e_min) / (E[j] - E[i])
        best = max(best, w * O[i] + (1 - w) * O[j])
    return best


def _check_result(mdp: TabularMDP, rm: np.ndarray, res: exact.ExactMM, k: int) -> np.ndarray:
    """Feasibility, complementary slackness, the certificate and the stationary policy; returns rho_sa."""
    e_min = float(res.e_min[k])
    scale = max(1.0, abs(res.objective[k]), abs(e_min))
    assert res.converged[k]
    assert res.bound[k] >= res.objective[k] - 1e-9 * scale  # weak duality
    assert res.certificate[k] <= 1e-9 * scale
    rho = exact.mixture_occupancy(mdp, rm, res, k)
    E = float(np.sum(rho * mdp.reward_sa))
    assert E >= e_min - 1e-9 * scale
    assert float(np.sum(rho * rm)) == pytest.approx(res.objective[k], abs=1e-9 * scale)
    if res.lam[k] > 0:  # complementary slackness: an active constraint is met with equality ...
        assert E == pytest.approx(e_min, abs=1e-9 * scale)
        # ... and both bracketing policies are optimal for r- + lambda* R: V(lambda*) is attained by each
        V, _, _, _ = exact._pi(mdp, mdp.reward_sa, rm, np.array([res.lam[k]]))
        for O_, E_ in ((res.obj_low[k], res.e_low[k]), (res.obj_high[k], res.e_high[k])):
            assert O_ + res.lam[k] * E_ == pytest.approx(V[0], abs=1e-9 * max(1.0, abs(V[0])))
    else:
        assert res.slack[k] >= -1e-9 * scale
    # the stationary policy rho_sa / rho_s has the mixture's occupancy (mass 1 / (1 - gamma))
    pi = exact.stationary_policy(mdp, rm, res, k)
    occ = solvers.occupancy_discounted(mdp, pi).state_action
    np.testing.assert_allclose(occ, rho, atol=1e-9 * float(rho.sum()))
    assert float(rho.sum()) == pytest.approx(1.0 / (1.0 - mdp.gamma), rel=1e-9)
    return rho


@settings(max_examples=60, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 2), S=st.integers(2, 7), A=st.integers(2, 3),
       gamma=st.sampled_from([0.5, 0.9, 0.99]), density=st.sampled_from([1.0, 0.4]), frac=st.floats(0.0, 1.0))
def test_discounted_exact_matches_highs(seed, S, A, gamma, density, frac):
    mdp, rm = _instance(seed, S, A, gamma, density)
    e_min = _e_min(mdp, rm, frac)
    res = exact.solve(mdp, rm, [e_min])
    ref = lp.solve_discounted(mdp, rm, e_min)
    scale = max(1.0, abs(ref.objective))
    assert res.objective[0] == pytest.approx(ref.objective, abs=1e-7 * scale)
    _check_result(mdp, rm, res, 0)


@pytest.mark.parametrize("seed", range(12))
def test_discounted_exact_matches_brute_force(seed):
    S, A = 2 + seed % 2, 2 + (seed // 2) % 2
    mdp, rm = _instance(seed, S, A, [0.5, 0.9, 0.99][seed % 3])
    E, O = _enumerate(mdp, rm)
    assert exact.max_return(mdp) == pytest.approx(E.max(), abs=1e-10 * max(1.0, abs(E.max())))
    fracs = np.linspace(0.0, 1.0, 9)
    e_mins = [_e_min(mdp, rm, f) for f in fracs]
    res = exact.solve(mdp, rm, e_mins)  # one batched search for the whole grid
    for k, e_min in enumerate(e_mins):
        scale = max(1.0, abs(O).max())
        assert res.objective[k] == pytest.approx(_brute_force(E, O, e_min), abs=1e-9 * scale)
        _check_result(mdp, rm, res, k)


def test_discounted_edge_cases():
    mdp, rm = _instance(5, 4, 3, 0.9)
    E, O = _enumerate(mdp, rm)
    E0, O0 = exact.anti_optimum(mdp, rm)
    assert O0 == pytest.approx(O.max(), abs=1e-10)
    # E_min <= E-: the unconstrained optimum is feasible, lambda* = 0, slack recorded
    res = exact.solve(mdp, rm, [E0 - 1.0, E0])
    assert np.all(res.lam == 0.0) and np.all(res.weight == 0.0)
    assert res.slack[0] == pytest.approx(1.0) and res.slack[1] == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(res.objective, O0, atol=1e-12)
    # E_min = E*: only reward-optimal policies are feasible; the best of them on r-
    E_star = exact.max_return(mdp)
    res = exact.solve(mdp, rm, [E_star])
    opt = np.abs(E - E_star) <= 1e-10 * max(1.0, abs(E_star))
    assert res.objective[0] == pytest.approx(O[opt].max(), abs=1e-9)
    assert res.e_high[0] == pytest.approx(E_star, abs=1e-10) and res.weight[0] == pytest.approx(0.0, abs=1e-9)
    _check_result(mdp, rm, res, 0)
    # E_min > E*: a ValueError naming e_min, its value and the largest achievable return
    with pytest.raises(ValueError, match=r"e_min: \[.*\] above the largest achievable return") as err:
        exact.solve(mdp, rm, [E_star + 0.5])
    assert f"{E_star:.10g}" in str(err.value) and f"{E_star + 0.5!r}"[:8] in str(err.value)


def test_discounted_ties():
    """Duplicated actions (identical transitions and rewards) and a constant anti-reward: every policy ties
    on r-, the solver still ends with a certified optimum and a deterministic answer."""
    mdp, rm = _instance(11, 4, 2, 0.9)
    P = np.concatenate([mdp.P, mdp.P], axis=1)  # actions 2, 3 duplicate 0, 1
    R = np.concatenate([mdp.reward_sa, mdp.reward_sa], axis=1)
    twin = TabularMDP(P, R, mdp.gamma, None, mdp.start)
    rm2 = np.concatenate([rm, rm], axis=1)
    e_mins = [_e_min(twin, rm2, f) for f in (0.0, 0.4, 0.8, 1.0)]
    res = exact.solve(twin, rm2, e_mins)
    ref = exact.solve(mdp, rm, e_mins)
    np.testing.assert_allclose(res.objective, ref.objective, atol=1e-9)
    assert np.all(res.actions_low < 2) and np.all(res.actions_high < 2)  # ties go to the lowest action
    for k in range(len(e_mins)):
        _check_result(twin, rm2, res, k)
    flat = exact.solve(twin, np.zeros_like(rm2), e_mins)
    np.testing.assert_allclose(flat.objective, 0.0, atol=1e-12)
    again = exact.solve(twin, rm2, e_mins)
    for f in ("objective", "lam", "weight", "actions_low", "actions_high"):
        assert np.array_equal(getattr(res, f), getattr(again, f))


# ------------------------------------------------------------------ solvers: exact discounted PI
@pytest.mark.parametrize("density", [1.0, 0.1])  # dense batched solve / sparse LU (P below 25% non-zeros)
def test_policy_iteration_matches_value_iteration(density):
    mdp = random_tabular_mdp(np.random.default_rng(3), n_states=40, n_actions=3, horizon=None, gamma=0.95,
                             density=density)
    assert solvers.transition_ops(mdp).sparse == (density < 1.0)
    rewards = np.random.default_rng(4).normal(size=(3, 40, 3))
    V, acts, sweeps = solvers.policy_iteration_discounted(mdp, rewards)
    assert sweeps >= 1
    for b in range(3):
        V_vi, Q_vi, _ = solvers.value_iteration_discounted(mdp, rewards[b], tol=1e-13)
        np.testing.assert_allclose(V[b], V_vi, atol=1e-9)
        # the returned actions are greedy for their own value
        q = Q_vi[np.arange(40), acts[b]]
        np.testing.assert_allclose(q, Q_vi.max(axis=1), atol=1e-9)
    ev = solvers.evaluate_deterministic_discounted(mdp, acts, rewards)  # (b, k, S)
    for b in range(3):
        pi = np.eye(3)[acts[b]]
        for k in range(3):
            np.testing.assert_allclose(ev[b, k], solvers.policy_evaluation_discounted(mdp, pi, rewards[k]),
                                       atol=1e-10)
        np.testing.assert_allclose(ev[b, b], V[b], atol=1e-12)


def test_policy_evaluation_rejects_bad_shapes():
    mdp = random_tabular_mdp(np.random.default_rng(0), n_states=3, n_actions=2, horizon=None)
    with pytest.raises(ValueError, match="actions"):
        solvers.evaluate_deterministic_discounted(mdp, np.array([[0, 1, 2]]), np.zeros((1, 3, 2)))
    with pytest.raises(ValueError, match="rewards"):
        solvers.evaluate_deterministic_discounted(mdp, np.zeros((1, 3), int), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="reward"):
        solvers.policy_iteration_discounted(mdp, np.zeros((3, 2)))
    with pytest.raises(ValueError, match="gamma"):
        solvers.policy_iteration_discounted(TabularMDP(mdp.P, mdp.reward, 1.0, 3, mdp.start), np.zeros((1, 3, 2)))
