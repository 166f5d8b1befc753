"""Exact tabular solvers: flow constraints, returns two ways, soft/hard VI, batching, properties."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_tabular_mdp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import logsumexp

from reward_privacy import solvers
from reward_privacy.mdp import TabularMDP


# ----------------------------------------------------------------- references
def reference_state_marginals(mdp: TabularMDP, pi: np.ndarray, horizon: int) -> np.ndarray:
    """d[t, s] for t = 0..H (H+1 rows) by explicit P_pi matrices, independent of solvers.occupancy."""
    S = mdp.n_states
    d = np.zeros((horizon + 1, S))
    d[0] = mdp.start
    for t in range(horizon):
        pi_t = pi if pi.ndim == 2 else pi[t]
        P_pi = np.einsum("sa,sak->sk", pi_t, mdp.P)  # P_pi[s, s2]
        d[t + 1] = P_pi.T @ d[t]
    return d


def random_time_varying_policy(rng: np.random.Generator, H: int, S: int, A: int) -> np.ndarray:
    pi = rng.random((H, S, A)) + 1e-3
    return pi / pi.sum(-1, keepdims=True)


def random_deterministic(rng: np.random.Generator, shape: tuple[int, ...], A: int) -> np.ndarray:
    return np.eye(A)[rng.integers(0, A, size=shape)]


@pytest.fixture
def mdp_sa(rng: np.random.Generator) -> TabularMDP:
    return random_tabular_mdp(rng, n_states=9, n_actions=4, horizon=25, gamma=0.95, state_reward=False)


# ------------------------------------------------------------ finite horizon
@pytest.mark.parametrize("gamma", [0.0, 0.5, 0.9, 1.0])
@pytest.mark.parametrize("H", [1, 2, 17])
def test_total_mass(rng: np.random.Generator, gamma: float, H: int) -> None:
    m = random_tabular_mdp(rng, n_states=7, n_actions=3, horizon=H, gamma=gamma)
    expected = sum(gamma**t for t in range(H))
    assert solvers.total_mass(gamma, H) == pytest.approx(expected, rel=1e-12)
    pi = random_time_varying_policy(rng, H, 7, 3)
    occ = solvers.occupancy(m, pi, stationary=False)
    assert occ.state.sum() == pytest.approx(expected, rel=1e-12)
    assert occ.state_action.sum() == pytest.approx(expected, rel=1e-12)
    assert occ.state_action.min() >= 0
    np.testing.assert_allclose(occ.state, occ.state_action.sum(-1), rtol=1e-13)
    assert solvers.total_mass(0.9, None) == pytest.approx(10.0)


def test_occupancy_matches_reference_marginals(rng: np.random.Generator, mdp_sa: TabularMDP) -> None:
    H, S, A, g = mdp_sa.horizon, mdp_sa.n_states, mdp_sa.n_actions, mdp_sa.gamma
    pi = random_time_varying_policy(rng, H, S, A)
    d = reference_state_marginals(mdp_sa, pi, H)
    disc = g ** np.arange(H)
    occ = solvers.occupancy(mdp_sa, pi)
    np.testing.assert_allclose(occ.state, disc @ d[:H], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(occ.state_action, np.einsum("t,ts,tsa->sa", disc, d[:H], pi), rtol=1e-12)


def test_finite_horizon_flow_per_t(rng: np.random.Generator, mdp_sa: TabularMDP) -> None:
    """Per-t recursion d_{t+1} = sum_{s,a} d_t(s) pi_t(a|s) P(s,a,.), read off occupancies of prefixes."""
    H, S, A, g = mdp_sa.horizon, mdp_sa.n_states, mdp_sa.n_actions, mdp_sa.gamma
    pi = random_time_varying_policy(rng, H, S, A)
    cum_s = [np.zeros(S)]
    cum_sa = [np.zeros((S, A))]
    for k in range(1, H + 1):
        occ = solvers.occupancy(mdp_sa.replace(horizon=k), pi[:k], stationary=False)
        cum_s.append(occ.state)
        cum_sa.append(occ.state_action)
    d = [(cum_s[t + 1] - cum_s[t]) / g**t for t in range(H)]  # d_t(s)
    x = [(cum_sa[t + 1] - cum_sa[t]) / g**t for t in range(H)]  # d_t(s) pi_t(a|s)
    np.testing.assert_allclose(d[0], mdp_sa.start, atol=1e-12)
    for t in range(H):
        np.testing.assert_allclose(x[t], d[t][:, None] * pi[t], atol=1e-10)
        assert d[t].sum() == pytest.approx(1.0, abs=1e-10)
    for t in range(H - 1):
        np.testing.assert_allclose(d[t + 1], np.einsum("sa,sak->k", x[t], mdp_sa.P), atol=1e-10)


def test_finite_horizon_flow_cumulative(rng: np.random.Generator, mdp_sa: TabularMDP) -> None:
    """rho_s = mu + gamma P^T rho_sa - gamma^H d_H (the finite-horizon Bellman flow constraint)."""
    H, S, A, g = mdp_sa.horizon, mdp_sa.n_states, mdp_sa.n_actions, mdp_sa.gamma
    pi = solvers.soft_vi(mdp_sa, inverse_temperature=3.0).policy
    occ = solvers.occupancy(mdp_sa, pi)
    d_H = reference_state_marginals(mdp_sa, pi, H)[H]
    rhs = mdp_sa.start + g * np.einsum("sa,sak->k", occ.state_action, mdp_sa.P) - g**H * d_H
    np.testing.assert_allclose(occ.state, rhs, atol=1e-11)


def test_stationary_policy_broadcast(rng: np.random.Generator, mdp_sa: TabularMDP) -> None:
    H, S, A = mdp_sa.horizon, mdp_sa.n_states, mdp_sa.n_actions
    pi = random_time_varying_policy(rng, 1, S, A)[0]
    a = solvers.occupancy(mdp_sa, pi, stationary=True)
    b = solvers.occupancy(mdp_sa, np.broadcast_to(pi, (H, S, A)), stationary=False)
    np.testing.assert_allclose(a.state_action, b.state_action, rtol=1e-13)
    # Auto-detection of the layout agrees with the explicit flag.
    np.testing.assert_array_equal(solvers.occupancy(mdp_sa, pi).state_action, a.state_action)
    # A custom start distribution.
    mu = np.eye(S)[3]
    c = solvers.occupancy(mdp_sa, pi, start=mu)
    assert c.state[3] >= 1.0  # d_0 puts all mass on state 3
    assert c.state.sum() == pytest.approx(solvers.total_mass(mdp_sa.gamma, H))
    assert not np.allclose(c.state, a.state)


@pytest.mark.parametrize("state_reward", [True, False])
@pytest.mark.parametrize("stationary", [True, False])
def test_return_two_ways(rng: np.random.Generator, state_reward: bool, stationary: bool) -> None:
    m = random_tabular_mdp(rng, n_states=10, n_actions=3, horizon=30, gamma=0.97, state_reward=state_reward)
    if stationary:
        pi = random_time_varying_policy(rng, 1, 10, 3)[0]
    else:
        pi = random_time_varying_policy(rng, 30, 10, 3)
    occ = solvers.occupancy(m, pi, stationary=stationary)
    by_occ = solvers.expected_return(occ.state_action, m.reward_sa)
    V = solvers.policy_evaluation(m, pi, stationary=stationary)
    assert V.shape == (30, 10)
    assert by_occ == pytest.approx(m.start @ V[0], rel=1e-12)
    if state_reward:
        assert by_occ == pytest.approx(occ.state @ m.reward, rel=1e-12)


def test_soft_vi_recursion_and_shapes(mdp_sa: TabularMDP) -> None:
    beta = 2.5
    out = solvers.soft_vi(mdp_sa, inverse_temperature=beta, return_q=True)
    H, S, A, g = mdp_sa.horizon, mdp_sa.n_states, mdp_sa.n_actions, mdp_sa.gamma
    assert out.policy.shape == (H, S, A) and out.V.shape == (H, S) and out.Q.shape == (H, S, A)
    r = beta * mdp_sa.reward_sa
    np.testing.assert_allclose(out.Q[H - 1], r)
    for t in range(H - 1):
        np.testing.assert_allclose(out.Q[t], r + g * np.einsum("sak,k->sa", mdp_sa.P, out.V[t + 1]), rtol=1e-12)
    np.testing.assert_allclose(out.V, logsumexp(out.Q, axis=-1), rtol=1e-12)
    np.testing.assert_allclose(out.policy, np.exp(out.Q - out.V[..., None]), rtol=1e-10, atol=1e-15)
    assert solvers.soft_vi(mdp_sa).Q is None


def test_soft_value_gradient_is_occupancy(rng: np.random.Generator) -> None:
    """d(mu . V_0) / d r(s) = rho_s(s) at inverse temperature 1 (the MCE dual's gradient, t < H)."""
    m = random_tabular_mdp(rng, n_states=6, n_actions=3, horizon=12, gamma=0.9)
    occ = solvers.occupancy(m, solvers.soft_vi(m).policy)
    eps = 1e-6
    grad = np.empty(6)
    for s in range(6):
        e = np.eye(6)[s] * eps
        up = m.start @ solvers.soft_vi(m, m.reward + e).V[0]
        dn = m.start @ solvers.soft_vi(m, m.reward - e).V[0]
        grad[s] = (up - dn) / (2 * eps)
    np.testing.assert_allclose(grad, occ.state, atol=1e-7)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("state_reward", [True, False])
def test_soft_vi_high_temperature_matches_hard(seed: int, state_reward: bool) -> None:
    m = random_tabular_mdp(np.random.default_rng(seed), n_states=15, n_actions=4, horizon=40,
                           gamma=0.95, state_reward=state_reward)
    hard = solvers.hard_vi(m)
    E_hard = solvers.expected_return(solvers.occupancy(m, hard.policy).state_action, m.reward_sa)
    assert E_hard == pytest.approx(m.start @ hard.V[0], rel=1e-12)
    soft = solvers.soft_vi(m, inverse_temperature=1e4).policy
    E_soft = solvers.expected_return(solvers.occupancy(m, soft).state_action, m.reward_sa)
    assert abs(E_soft - E_hard) <= 1e-6 * abs(E_hard)
    assert E_soft <= E_hard + 1e-12


@pytest.mark.parametrize("seed", [3, 4])
def test_optimal_beats_random_deterministic(seed: int) -> None:
    rng = np.random.default_rng(seed)
    m = random_tabular_mdp(rng, n_states=12, n_actions=3, horizon=20, gamma=0.9, density=0.5)
    H, S, A = 20, 12, 3
    V_hard = solvers.hard_vi(m).V[0]  # (S,)
    E_soft = solvers.optimal_return(m)  # the paper's "optimal" (soft VI at 250)
    stat = random_deterministic(rng, (150, S), A)  # (150, S, A) stationary
    tv = random_deterministic(rng, (150, H, S), A)  # (150, H, S, A) time-varying
    V_stat = solvers.policy_evaluation(m, stat, stationary=True)[:, 0]  # (150, S)
    V_tv = solvers.policy_evaluation(m, tv, stationary=False)[:, 0]
    V_rand = np.concatenate([V_stat, V_tv])  # (300, S)
    assert np.all(V_rand <= V_hard + 1e-12)  # optimal in every state, not just at the start
    E_rand = V_rand @ m.start
    assert E_soft > E_rand.max()
    assert m.start @ V_hard >= E_soft - 1e-9


def test_soft_vi_stable_extreme(rng: np.random.Generator) -> None:
    m = random_tabular_mdp(rng, n_states=20, n_actions=5, horizon=200, gamma=0.99, state_reward=False)
    r = 1e3 * np.sign(m.reward) * np.abs(m.reward) ** 0.2  # |r| up to 1e3
    out = solvers.soft_vi(m, r, inverse_temperature=1e4, return_q=True)
    assert np.all(np.isfinite(out.policy)) and np.all(np.isfinite(out.V))
    np.testing.assert_allclose(out.policy.sum(-1), 1.0, atol=1e-12)
    assert out.policy.min() >= 0
    # The policy is (numerically) the greedy one of hard VI on r.
    hard = solvers.hard_vi(m, r)
    np.testing.assert_array_equal(out.policy.argmax(-1), hard.policy.argmax(-1))
    np.testing.assert_allclose(out.V / 1e4, hard.V, rtol=1e-9)


def test_batched_equals_loop(rng: np.random.Generator, mdp_sa: TabularMDP) -> None:
    S, A, H = mdp_sa.n_states, mdp_sa.n_actions, mdp_sa.horizon
    for shape in [(4, S), (4, S, A), (2, 3, S)]:
        R = rng.normal(size=shape)
        batch = solvers.soft_vi(mdp_sa, R, inverse_temperature=7.0, return_q=True)
        k = 2 if shape[-2:] == (S, A) else 1  # reward dims: (S, A) or (S,)
        flatR = R.reshape(-1, *shape[-k:])
        flat_pi = batch.policy.reshape(-1, H, S, A)
        flat_V = batch.V.reshape(-1, H, S)
        occ_b = solvers.occupancy(mdp_sa, batch.policy, stationary=False)
        ret_b = solvers.expected_return(occ_b.state_action, mdp_sa.reward_sa)
        hard_b = solvers.hard_vi(mdp_sa, R)
        pe_b = solvers.policy_evaluation(mdp_sa, batch.policy, R, stationary=False)
        assert ret_b.shape == shape[:-k] and batch.policy.shape == (*shape[:-k], H, S, A)
        for i, r in enumerate(flatR):
            one = solvers.soft_vi(mdp_sa, r, inverse_temperature=7.0, return_q=True)
            np.testing.assert_allclose(flat_pi[i], one.policy, rtol=1e-12, atol=1e-300)
            np.testing.assert_allclose(flat_V[i], one.V, rtol=1e-12)
            occ = solvers.occupancy(mdp_sa, one.policy)
            np.testing.assert_allclose(occ_b.state_action.reshape(-1, S, A)[i], occ.state_action, rtol=1e-12)
            assert ret_b.reshape(-1)[i] == pytest.approx(
                solvers.expected_return(occ.state_action, mdp_sa.reward_sa), rel=1e-12)
            np.testing.assert_array_equal(hard_b.policy.reshape(-1, H, S, A)[i], solvers.hard_vi(mdp_sa, r).policy)
            np.testing.assert_allclose(pe_b.reshape(-1, H, S)[i],
                                       solvers.policy_evaluation(mdp_sa, one.policy, r), rtol=1e-12, atol=1e-14)
    # A batch of stationary policies.
    pis = random_deterministic(rng, (5, S), A)
    occ_b = solvers.occupancy(mdp_sa, pis, stationary=True)
    for i in range(5):
        np.testing.assert_allclose(occ_b.state[i], solvers.occupancy(mdp_sa, pis[i]).state, rtol=1e-12)


def test_batch_size_equal_to_states(rng: np.random.Generator) -> None:
    """A batch of B = S state rewards with A = S is read as a batch, not as one (S, A) reward."""
    m = random_tabular_mdp(rng, n_states=3, n_actions=3, horizon=5)
    R = rng.normal(size=(3, 3))  # ambiguous: the documented rule reads (S, A)
    out = solvers.soft_vi(m, R).policy
    assert out.shape == (5, 3, 3)
    Rb = rng.normal(size=(2, 3, 3))
    assert solvers.soft_vi(m, Rb).policy.shape == (2, 5, 3, 3)


def test_policy_from_occupancy_round_trip(rng: np.random.Generator) -> None:
    S, A = 8, 3
    P = rng.random((S, A, S))
    P[:, :, 5:] = 0.0  # states 5, 6, 7 are never reached
    P /= P.sum(-1, keepdims=True)
    m = TabularMDP(P, rng.normal(size=S), 0.9, 15, np.eye(S)[0])
    pi = random_time_varying_policy(rng, 1, S, A)[0]
    occ = solvers.occupancy(m, pi)
    back = solvers.policy_from_occupancy(occ.state_action)
    np.testing.assert_allclose(back[:5], pi[:5], rtol=1e-12)
    np.testing.assert_array_equal(back[5:], np.eye(A)[[0, 0, 0]])
    # The stationary policy of the time-varying soft-VI occupancy reproduces that occupancy's first
    # step (and is a distribution in every state), batched too.
    pis = solvers.soft_vi(m, rng.normal(size=(4, S)), inverse_temperature=5).policy
    rho = solvers.occupancy(m, pis, stationary=False).state_action  # (4, S, A)
    stat = solvers.policy_from_occupancy(rho)
    np.testing.assert_allclose(stat.sum(-1), 1.0)
    for i in range(4):
        np.testing.assert_allclose(stat[i], solvers.policy_from_occupancy(rho[i]))
        np.testing.assert_array_equal(stat[i, 5:], np.eye(A)[[0, 0, 0]])


def test_causal_entropy(rng: np.random.Generator, mdp_sa: TabularMDP) -> None:
    S, A, H, g = mdp_sa.n_states, mdp_sa.n_actions, mdp_sa.horizon, mdp_sa.gamma
    det = random_deterministic(rng, (S,), A)
    assert abs(solvers.causal_entropy(solvers.occupancy(mdp_sa, det).state_action)) < 1e-8
    uni = solvers.occupancy(mdp_sa, solvers.uniform_policy(mdp_sa)).state_action
    assert solvers.causal_entropy(uni) == pytest.approx(solvers.total_mass(g, H) * np.log(A), rel=1e-9)
    both = solvers.causal_entropy(np.stack([uni, uni]))
    assert both.shape == (2,)


def test_soft_value_identity_discounted(rng: np.random.Generator) -> None:
    """At inverse temperature 1: mu . V_soft = return + causal entropy (stationary, infinite horizon)."""
    m = random_tabular_mdp(rng, n_states=10, n_actions=4, horizon=None, gamma=0.9, state_reward=False)
    V, Q, pi = solvers.soft_vi_discounted(m)
    occ = solvers.occupancy_discounted(m, pi)
    lhs = m.start @ V
    rhs = solvers.expected_return(occ.state_action, m.reward_sa) + solvers.causal_entropy(occ.state_action)
    assert lhs == pytest.approx(rhs, rel=1e-8)


# ---------------------------------------------------------- infinite horizon
@pytest.fixture
def mdp_inf(rng: np.random.Generator) -> TabularMDP:
    return random_tabular_mdp(rng, n_states=11, n_actions=3, horizon=None, gamma=0.9, state_reward=False)


def test_discounted_flow_and_mass(rng: np.random.Generator, mdp_inf: TabularMDP) -> None:
    pi = random_time_varying_policy(rng, 1, 11, 3)[0]
    occ = solvers.occupancy_discounted(mdp_inf, pi)
    g = mdp_inf.gamma
    assert occ.state.sum() == pytest.approx(1 / (1 - g), rel=1e-12)
    assert occ.state.min() >= 0
    rhs = mdp_inf.start + g * np.einsum("sa,sak->k", occ.state_action, mdp_inf.P)
    np.testing.assert_allclose(occ.state, rhs, rtol=1e-12)
    np.testing.assert_allclose(occ.state_action, occ.state[:, None] * pi)
    # Return two ways, and the long finite horizon converges to it.
    V = solvers.policy_evaluation_discounted(mdp_inf, pi)
    E = solvers.expected_return(occ.state_action, mdp_inf.reward_sa)
    assert E == pytest.approx(mdp_inf.start @ V, rel=1e-12)
    long = mdp_inf.replace(horizon=400)  # gamma^400 ~ 5e-19
    np.testing.assert_allclose(solvers.occupancy(long, pi).state, occ.state, rtol=1e-12)


@pytest.mark.parametrize("beta", [0.5, 1.0, 30.0])
def test_soft_vi_discounted_equals_soft_pi(mdp_inf: TabularMDP, beta: float) -> None:
    V1, Q1, pi1 = solvers.soft_vi_discounted(mdp_inf, inverse_temperature=beta)
    V2, Q2, pi2 = solvers.soft_policy_iteration(mdp_inf, inverse_temperature=beta)
    np.testing.assert_allclose(V1, V2, rtol=1e-9)
    np.testing.assert_allclose(pi1, pi2, atol=1e-9)
    g, r = mdp_inf.gamma, beta * mdp_inf.reward_sa
    # The soft Bellman fixed point, checked directly.
    np.testing.assert_allclose(V1, logsumexp(r + g * np.einsum("sak,k->sa", mdp_inf.P, V1), axis=1), rtol=1e-10)
    # The finite-horizon soft VI's first step converges to the fixed point as H grows.
    fh = solvers.soft_vi(mdp_inf.replace(horizon=500), inverse_temperature=beta)
    np.testing.assert_allclose(fh.V[0], V1, rtol=1e-9)
    np.testing.assert_allclose(fh.policy[0], pi1, atol=1e-9)


def test_hard_vi_discounted(rng: np.random.Generator, mdp_inf: TabularMDP) -> None:
    V, Q, pi = solvers.value_iteration_discounted(mdp_inf)
    np.testing.assert_allclose(V, Q.max(1), rtol=1e-10)
    np.testing.assert_allclose(solvers.policy_evaluation_discounted(mdp_inf, pi), V, rtol=1e-8)
    for det in random_deterministic(rng, (50, 11), 3):
        assert np.all(solvers.policy_evaluation_discounted(mdp_inf, det) <= V + 1e-8)
    # Soft VI at a high inverse temperature tends to hard VI.
    Vs, _, pis = solvers.soft_vi_discounted(mdp_inf, inverse_temperature=1e4)
    np.testing.assert_allclose(solvers.policy_evaluation_discounted(mdp_inf, pis), V, rtol=1e-6)


def test_wrong_horizon_kind_errors(mdp_inf: TabularMDP, small_mdp: TabularMDP) -> None:
    with pytest.raises(ValueError, match="^horizon: None"):
        solvers.soft_vi(mdp_inf)
    with pytest.raises(ValueError, match="^horizon: None"):
        solvers.occupancy(mdp_inf, solvers.uniform_policy(mdp_inf))
    one = small_mdp.replace(gamma=1.0)
    with pytest.raises(ValueError, match="^gamma: 1.0"):
        solvers.soft_vi_discounted(one)
    with pytest.raises(ValueError, match="^reward: shape"):
        solvers.soft_vi(small_mdp, np.zeros(5))
    with pytest.raises(ValueError, match="^policy: shape"):
        solvers.occupancy(small_mdp, np.zeros((12, 2)))


# ------------------------------------------------------------- reference returns
def test_solve_and_reference_returns(small_mdp: TabularMDP) -> None:
    sol = solvers.solve(small_mdp)
    pi = solvers.soft_vi(small_mdp, inverse_temperature=250).policy
    np.testing.assert_array_equal(sol.policy, pi)
    assert sol.expected_return == pytest.approx(small_mdp.start @ solvers.policy_evaluation(small_mdp, pi)[0])
    uni = solvers.policy_evaluation(small_mdp, solvers.uniform_policy(small_mdp))[0] @ small_mdp.start
    assert solvers.uniform_return(small_mdp) == pytest.approx(uni, rel=1e-12)
    assert solvers.baseline_return(small_mdp) == solvers.uniform_return(small_mdp)
    assert solvers.baseline_return(small_mdp.replace(baseline="zero")) == 0.0
    assert sol.expected_return > solvers.uniform_return(small_mdp)


def _returns_by_enumeration(mdp: TabularMDP) -> np.ndarray:
    """The true return of every deterministic time-varying policy a[t, s] (A^(H S) of them), by backward
    evaluation written here: V_t(s) = R(s, a) + gamma sum_s2 P(s, a, s2) V_{t+1}(s2), return start . V_0."""
    S, A, H = mdp.n_states, mdp.n_actions, int(mdp.horizon)
    R = np.broadcast_to(mdp.reward[:, None], (S, A)) if mdp.reward.ndim == 1 else mdp.reward
    acts = np.array(np.meshgrid(*[np.arange(A)] * (H * S), indexing="ij")).reshape(H * S, -1).T
    acts = acts.reshape(-1, H, S)  # (N, H, S)
    V = np.zeros((acts.shape[0], S))
    rows = np.arange(S)
    for t in range(H - 1, -1, -1):
        a = acts[:, t, :]  # (N, S)
        V = R[rows, a] + mdp.gamma * np.einsum("nst,nt->ns", mdp.P[rows, a], V)
    return V @ mdp.start


def _return_of(mdp: TabularMDP, pi: np.ndarray) -> float:
    """Backward evaluation (written here) of a time-varying stochastic policy pi[t, s, a]."""
    R = np.broadcast_to(mdp.reward[:, None], pi.shape[1:]) if mdp.reward.ndim == 1 else mdp.reward
    V = np.zeros(mdp.n_states)
    for t in range(pi.shape[0] - 1, -1, -1):
        V = (pi[t] * (R + mdp.gamma * mdp.P @ V)).sum(axis=1)
    return float(mdp.start @ V)


@pytest.mark.parametrize(("seed", "S", "A", "H", "gamma", "state_reward"), [
    (0, 3, 2, 4, 0.9, True), (1, 2, 3, 4, 1.0, False), (2, 3, 2, 4, 0.5, False), (3, 4, 2, 3, 0.99, True),
])
def test_e_star_against_brute_force_optimum(seed, S, A, H, gamma, state_reward) -> None:
    """E* (soft VI at inverse temperature 250) is within the entropy bound of the hard optimum found by
    enumerating every deterministic time-varying policy, and beats every random stochastic policy up to
    that bound: 0 <= J_max - E* <= log(A)/250 * sum_{t<H} gamma^t, and E* >= J(pi) - the same bound."""
    rng = np.random.default_rng(seed)
    m = random_tabular_mdp(rng, n_states=S, n_actions=A, horizon=H, gamma=gamma, state_reward=state_reward)
    J = _returns_by_enumeration(m)
    assert J.size == A ** (H * S)
    J_max = J.max()
    bound = np.log(A) / 250.0 * solvers.total_mass(gamma, H)
    E_star = solvers.optimal_return(m)
    assert J_max - bound <= E_star <= J_max + 1e-12
    assert J_max - np.median(J) > 10 * bound  # the bound is tight compared with the spread of returns
    random_pis = rng.dirichlet(np.full(A, 0.3), size=(200, H, S))  # (200, H, S, A)
    J_rand = np.array([_return_of(m, p) for p in random_pis])
    assert J_rand.max() <= J_max + 1e-12  # the enumeration is the optimum (a check of the check)
    assert np.all(E_star >= J_rand - bound)


# ----------------------------------------------------------------- properties
@st.composite
def mdps(draw) -> TabularMDP:
    S = draw(st.integers(1, 7))
    A = draw(st.integers(1, 4))
    H = draw(st.integers(1, 12))
    gamma = draw(st.sampled_from([0.0, 0.3, 0.9, 0.99, 1.0]))
    seed = draw(st.integers(0, 2**31 - 1))
    density = draw(st.sampled_from([0.3, 1.0]))
    rng = np.random.default_rng(seed)
    m = random_tabular_mdp(rng, S, A, H, gamma, density=density, state_reward=draw(st.booleans()))
    start = rng.random(S)
    return m.replace(start=start / start.sum())


@settings(max_examples=40, derandomize=True, deadline=None)
@given(m=mdps(), beta=st.sampled_from([0.1, 1.0, 250.0]))
def test_property_random_mdps(m: TabularMDP, beta: float) -> None:
    H, S, A, g = m.horizon, m.n_states, m.n_actions, m.gamma
    soft = solvers.soft_vi(m, inverse_temperature=beta)
    np.testing.assert_allclose(soft.policy.sum(-1), 1.0, atol=1e-12)
    occ = solvers.occupancy(m, soft.policy)
    mass = solvers.total_mass(g, H)
    assert occ.state_action.sum() == pytest.approx(mass, rel=1e-10)
    assert occ.state_action.min() >= 0
    d_H = reference_state_marginals(m, soft.policy, H)[H]
    flow = m.start + g * np.einsum("sa,sak->k", occ.state_action, m.P) - g**H * d_H
    np.testing.assert_allclose(occ.state, flow, atol=1e-10 * max(1.0, mass))
    E = solvers.expected_return(occ.state_action, m.reward_sa)
    assert E == pytest.approx(m.start @ solvers.policy_evaluation(m, soft.policy)[0], rel=1e-9, abs=1e-10)
    hard = solvers.hard_vi(m)
    assert E <= m.start @ hard.V[0] + 1e-9
    # Soft VI's value bounds: hard <= soft/beta <= hard + log(A) * mass / beta.
    v_soft = soft.V[0] / beta
    assert np.all(hard.V[0] <= v_soft + 1e-9)
    assert np.all(v_soft <= hard.V[0] + np.log(A) * mass / beta + 1e-9)
    ent = solvers.causal_entropy(occ.state_action)
    assert -1e-9 <= ent <= mass * np.log(A) + 1e-9
