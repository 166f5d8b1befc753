"""MM, MEIR, MMBE, MM^mix: constraints, the search, the LP, determinism, entropy (C10, C11), Lemma 1."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reward_privacy import anti_rewards, planners, solvers
from reward_privacy.planners import lp as LP
from reward_privacy.planners import meir as MEIR
from reward_privacy.planners import mm as MM
from reward_privacy.planners._search import bisect_batch, bisect_scalar
from tests.conftest import random_tabular_mdp

CHEAP_W1 = dict(n_outer=3, n_inner=10)


def _setup(seed, **kw):
    mdp = random_tabular_mdp(np.random.default_rng(seed), **kw)
    return mdp, planners.reference(mdp)


@pytest.fixture(scope="module")
def base():
    mdp, ref = _setup(0)
    return mdp, ref, anti_rewards.make("tau_kl", mdp, ref, rng=0)


# ------------------------------------------------------------------------------ constraint
@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), S=st.integers(3, 7), A=st.integers(2, 3), H=st.integers(3, 15),
       frac=st.floats(0.0, 1.0), name=st.sampled_from(anti_rewards.NAMES))
def test_constraint_holds_for_mm_meir_mix(seed, S, A, H, frac, name):
    """Every MM (search policy), MEIR and MM^mix policy earns >= E_min - 1e-4."""
    mdp, ref = _setup(seed, n_states=S, n_actions=A, horizon=H)
    params = CHEAP_W1 if name.startswith("w1") else {}
    anti = anti_rewards.make(name, mdp, ref, rng=seed, **params)
    if anti.e_minus > ref.e_hat:
        with pytest.raises(planners.SeedSkipped, match=f"seed {seed}"):
            planners.check_anti_reward(ref, anti, seed)
        return
    lo = max(anti.e_minus, ref.e_hat)
    e_min = lo + (ref.e_star - lo) * frac
    tv = planners.plan(mdp, "mm", e_min=e_min, ref=ref, anti_reward=anti, stationary=False)
    assert tv.expected_return >= e_min - 1e-4
    st_ = planners.plan(mdp, "mm", e_min=e_min, ref=ref, anti_reward=anti)
    assert st_.diagnostics["e_search"] >= e_min - 1e-4
    assert st_.expected_return >= e_min - 1e-4  # the default (stationary, enforced) policy itself
    authors = planners.plan(mdp, "mm", e_min=e_min, ref=ref, anti_reward=anti, enforce_constraint=False)
    if authors.expected_return >= e_min:
        np.testing.assert_array_equal(authors.policy, st_.policy)  # repair only where the authors' fails
    # The stationary result's reported return is its own (independent evaluation).
    V = solvers.policy_evaluation(mdp, st_.policy, stationary=st_.policy.ndim == 2)
    assert mdp.start @ V[0] == pytest.approx(st_.expected_return, abs=1e-9)
    me = planners.plan(mdp, "meir", e_min=e_min, ref=ref)
    assert me.expected_return >= e_min - 1e-4
    if name.startswith("w1"):
        try:
            mix = planners.plan(mdp, "mm_mix", e_min=max(e_min, lo), ref=ref, anti_reward=name, n_modes=2,
                                seed=seed, anti_params=CHEAP_W1)
        except (planners.SeedSkipped, ValueError):
            return  # another mode's E- above E_hat or above this E_min
        assert mix.expected_return >= max(e_min, lo) - 1e-4


def test_mm_search_return_monotone_in_lambda(base):
    mdp, ref, anti = base
    lams = np.linspace(0, 250, 60)
    E = MM.evaluate_batch(mdp, anti.reward, lams)[0]
    assert np.all(np.diff(E) >= -1e-9)
    Em = MEIR.evaluate_batch(mdp, lams)[0]
    assert np.all(np.diff(Em) >= -1e-9)


def test_batched_grid_equals_scalar_algorithm(base):
    mdp, ref, anti = base
    grid = planners.constraint_grid(ref)
    batch = MM.bisection_grid(mdp, anti.reward, grid, n_iter=750)
    for e, b in zip(grid, batch):
        s = MM.bisection(mdp, anti.reward, e, n_iter=750)
        assert s.lams == b.lams
        np.testing.assert_allclose(s.value[2], b.value[2], atol=1e-12)
    mb = MEIR.meir_grid(mdp, grid)
    for e, b in zip(grid, mb):
        s = MEIR.meir(mdp, e)
        assert s.lam == b.lam and s.diagnostics["iterations"] == b.diagnostics["iterations"]


def test_bisection_stall_shortcut_is_exact():
    """An unreachable E_min: the shortcut stops at the float64 fixed point, which a plain loop of
    all n_iter evaluations also ends on."""
    f = lambda lam: (np.tanh(lam / 50.0),)  # noqa: E731
    s = bisect_scalar(f, 2.0, n_iter=750)
    assert s.stalled and not s.converged and len(s.lams) < 100
    lo, hi, lam = 0.0, 250.0, 125.0
    for _ in range(750):
        if f(lam)[0] < 2.0:
            lo = lam
        else:
            hi = lam
        lam = (lo + hi) / 2
    assert s.lam == lam
    b = bisect_batch(lambda l: (np.tanh(l / 50.0),), np.array([2.0, 0.5]), n_iter=750)
    assert b[0].lams == s.lams and b[1].converged


# ------------------------------------------------------------------------------- LP
@pytest.mark.parametrize("name", ["tau_kl", "jensen_shannon", "total_variation", "hellinger"])
def test_lp_upper_bounds_bisection(name):
    mdp, ref = _setup(1)
    anti = anti_rewards.make(name, mdp, ref, rng=0)
    grid = planners.constraint_grid(ref)[2:10:3]
    res = planners.plan_grid(mdp, "mm", grid, ref=ref, anti_reward=anti, lp_gap=True)
    for r in res:
        assert r.diagnostics["lp_gap"] >= -1e-7
        if name == "tau_kl" and r.diagnostics["converged"]:
            assert r.diagnostics["lp_gap_rel"] <= 1e-3


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_lp_dual_equals_bisection_lambda(seed):
    mdp, ref = _setup(seed)
    anti = anti_rewards.make("tau_kl", mdp, ref, rng=0)
    grid = planners.constraint_grid(ref, [0.3, 0.5, 0.7])
    for r in planners.plan_grid(mdp, "mm", grid, ref=ref, anti_reward=anti, lp_gap=True):
        assert r.diagnostics["converged"]
        assert r.diagnostics["lp_lam"] == pytest.approx(r.lam, rel=1e-2)


def test_lp_method_exact_and_c11_vertex():
    """The finite LP policy meets E_min exactly; a vertex solution randomises at <= 1 (t, s) (C11)."""
    rng = np.random.default_rng(4)
    mdp = random_tabular_mdp(rng, n_states=8, n_actions=3, horizon=10)
    mdp = mdp.replace(start=np.full(8, 1 / 8))
    ref = planners.reference(mdp)
    anti = anti_rewards.make("tau_kl", mdp, ref, rng=0)
    e = float(planners.constraint_grid(ref, [0.5])[0])
    r = planners.plan(mdp, "mm", e_min=e, ref=ref, anti_reward=anti, method="lp")
    assert r.expected_return == pytest.approx(e, abs=1e-7)
    res = LP.solve_finite(mdp, anti.reward, e, method="highs-ds")
    split = (res.rho > 1e-9 * res.rho.sum(-1, keepdims=True)).sum(-1) > 1
    assert split.sum() <= 1
    d = LP.solve_discounted(mdp, anti.reward, e, method="highs-ds")
    assert ((d.rho > 1e-9 * d.rho.sum(-1, keepdims=True)).sum(-1) > 1).sum() <= 1


def test_lp_infeasible_is_value_error(base):
    mdp, ref, anti = base
    with pytest.raises(ValueError, match="infeasible"):
        LP.solve_finite(mdp, anti.reward, 10 * abs(ref.e_star) + 10)


def test_primal_dual_converges_to_bisection_lambda(base):
    mdp, ref, anti = base
    grid = planners.constraint_grid(ref, [0.2, 0.5, 0.8])
    pd = planners.plan_grid(mdp, "mm", grid, ref=ref, anti_reward=anti, method="primal_dual")
    bs = planners.plan_grid(mdp, "mm", grid, ref=ref, anti_reward=anti)
    for p, b in zip(pd, bs):
        assert p.diagnostics["converged"]
        assert p.lam == pytest.approx(b.lam, rel=1e-2)


# -------------------------------------------------------------- determinism, entropy, Lemma 1
def _mass_on_argmax(rho_sa):
    return float((rho_sa.max(-1)).sum() / rho_sa.sum())


def _n_split(rho_sa):
    """States with mass whose action distribution has max probability < 0.99."""
    tot = rho_sa.sum(-1)
    pmax = rho_sa.max(-1) / np.where(tot > 0, tot, 1)
    return int(((pmax < 0.99) & (tot > 1e-9)).sum())


def test_c11_mm_deterministic_meir_not(base):
    """MM randomises at <= 2 of 12 states (the constraint's tie state, plus the time-varying -> stationary
    mixing); MEIR randomises everywhere below r = 1."""
    mdp, ref, anti = base
    grid = planners.constraint_grid(ref, [0.3, 0.6, 0.9])
    for m, e in zip(planners.plan_grid(mdp, "mm", grid, ref=ref, anti_reward=anti),
                    planners.plan_grid(mdp, "meir", grid, ref=ref)):
        assert _n_split(m.state_action_occupancy) <= 2
        assert _n_split(e.state_action_occupancy) == mdp.n_states
        assert _mass_on_argmax(e.state_action_occupancy) < 0.9 < _mass_on_argmax(m.state_action_occupancy)
        assert e.policy.min() > 0 and e.entropy > 2 * m.entropy


def test_c10_mmbe_entropy_grows_with_beta(base):
    mdp, ref, anti = base
    e = planners.constraint_grid(ref, [0.5])
    ent = [planners.plan_grid(mdp, "mmbe", e, ref=ref, anti_reward=anti, beta=b)[0].entropy
           for b in (0.01, 0.05, 0.1, 1.0, 10.0)]
    assert np.all(np.diff(ent) > 0)


def test_c10_mix_entropy_grows_with_modes():
    mdp, ref = _setup(3)
    e = planners.constraint_grid(ref, [0.5])
    ent = []
    for n in (1, 2, 4):
        r = planners.plan_grid(mdp, "mm_mix", e, ref=ref, n_modes=n, seed=11, anti_params=CHEAP_W1)[0]
        np.testing.assert_allclose(r.state_action_occupancy, np.mean([m.state_action_occupancy for m in r.modes], 0))
        # Causal entropy is concave in the occupancy: a mixture is at least as random as its modes on average.
        assert r.entropy >= np.mean([m.entropy for m in r.modes]) - 1e-9
        ent.append(r.entropy)
    # More modes than one: more entropy (not necessarily monotone from 2 to 4 on one instance).
    assert ent[0] < ent[1] and ent[0] < ent[2]


def test_lemma1_meir_is_merl_on_scaled_reward(base):
    mdp, ref, _ = base
    e = float(planners.constraint_grid(ref, [0.6])[0])
    me = planners.plan(mdp, "meir", e_min=e, ref=ref)
    np.testing.assert_allclose(me.policy, solvers.soft_vi(mdp, me.lam * mdp.reward_sa).policy, atol=1e-12)
    # Max-entropy among feasible policies: perturbations meeting E >= E_min have lower causal entropy
    # (time-varying discounted causal entropy, the quantity soft VI maximises with lambda E).
    def caus_ent(pi):
        H = pi.shape[0]
        d, h = mdp.start.copy(), 0.0
        for t in range(H):
            h += mdp.gamma**t * d @ -(pi[t] * np.log(pi[t])).sum(-1)
            d = np.einsum("s,sa,sat->t", d, pi[t], mdp.P)
        return h
    h0 = caus_ent(me.policy)
    rng = np.random.default_rng(0)
    tested = 0
    for _ in range(300):
        logits = np.log(me.policy) + rng.normal(0, 0.05, me.policy.shape)
        pi = np.exp(logits) / np.exp(logits).sum(-1, keepdims=True)
        E = solvers.expected_return(solvers.occupancy(mdp, pi, stationary=False).state_action, mdp.reward_sa)
        if E >= me.expected_return:
            tested += 1
            assert caus_ent(pi) <= h0 + 1e-9
    assert tested > 5


# ---------------------------------------------------------------------- errors, skipping
def test_feasible_range_errors(base):
    mdp, ref, anti = base
    with pytest.raises(ValueError, match="feasible range"):
        planners.plan(mdp, "mm", e_min=ref.e_star + 1.0, ref=ref, anti_reward=anti)
    with pytest.raises(ValueError, match="not finite"):
        planners.plan(mdp, "mm", e_min=float("nan"), ref=ref, anti_reward=anti)
    with pytest.raises(ValueError, match="beta"):
        planners.plan(mdp, "mmbe", e_min=ref.e_hat, ref=ref, anti_reward=anti)
    with pytest.raises(ValueError, match="planner"):
        planners.plan(mdp, "mmx", e_min=ref.e_hat, ref=ref)


def test_seed_skipped_names_seed_and_values(base):
    mdp, ref, _ = base
    bad = anti_rewards.AntiReward("tau_kl", mdp.reward_sa.copy(), ref.e_star, {})
    with pytest.raises(planners.SeedSkipped, match=r"seed 42.*E- = .*E_hat = "):
        planners.plan(mdp, "mm", e_min=ref.e_star, ref=ref, anti_reward=bad, seed=42)


def test_reference_quantities(base):
    mdp, ref, _ = base
    # E*: its own policy's return by backward evaluation (not the occupancy), within the entropy bound of
    # the hard-VI optimum: J_hard - log(A)/250 * sum_t gamma^t <= E* <= J_hard.
    assert ref.e_star == pytest.approx(float(mdp.start @ solvers.policy_evaluation(mdp, ref.pi_star)[0]), abs=1e-10)
    e_hard = float(mdp.start @ solvers.hard_vi(mdp).V[0])
    bound = np.log(mdp.n_actions) / 250.0 * solvers.total_mass(mdp.gamma, mdp.horizon)
    assert e_hard - bound <= ref.e_star <= e_hard + 1e-12
    assert ref.e_hat == pytest.approx(solvers.baseline_return(mdp))
    np.testing.assert_allclose(ref.pi_stoch.sum(-1), 1.0)
    assert ref.rho_stoch_sa.sum() == pytest.approx(solvers.total_mass(mdp.gamma, mdp.horizon))
    assert solvers.expected_return(ref.rho_stoch_sa, mdp.reward_sa) == pytest.approx(ref.e_star, abs=1e-4)
    g = planners.constraint_grid(ref)
    assert g[0] == ref.e_hat and g[-1] == pytest.approx(ref.e_star) and len(g) == 11


def test_cli_plan_writes_fields(tmp_path, base):
    from reward_privacy.cli import main

    mdp, ref, _ = base
    mdp.save(tmp_path / "m.npz")
    out = tmp_path / "p.npz"
    assert main(["plan", "--mdp", str(tmp_path / "m.npz"), "--planner", "mm", "--anti-reward", "tau_kl",
                 "--fraction", "0.5", "--seed", "0", "--out", str(out)]) == 0
    z = np.load(out)
    for k in ("policy", "state_occupancy", "state_action_occupancy", "expected_return", "lam", "e_min",
              "e_star", "e_hat"):
        assert k in z.files
    assert float(z["e_star"]) == pytest.approx(ref.e_star)
    assert main(["plan", "--mdp", str(tmp_path / "m.npz"), "--planner", "mm", "--anti-reward", "tau_kl",
                 "--e-min", "1e6", "--seed", "0", "--out", str(out)]) == 2


def _loop_soft_vi_occupancy(P, R, gamma: float, H: int, start, beta: float):
    """Reference in plain loops: for rewards R[b][s][a], the finite-horizon soft Bellman backup
    Q_t(s, a) = beta R(s, a) + gamma sum_s2 P(s, a, s2) V_{t+1}(s2) (V_H = 0), V_t = log sum_a exp Q_t,
    pi_t = exp(Q_t - V_t), then the forward recursion rho(s, a) = sum_t gamma^t d_t(s) pi_t(a|s),
    d_{t+1}(s2) = sum_{s,a} d_t(s) pi_t(a|s) P(s, a, s2), d_0 = start. Returns lists pi[b][t][s][a], rho[b][s][a]."""
    import math

    S, A = len(P), len(P[0])
    pis, rhos = [], []
    for Rb in R:
        pi = [[[0.0] * A for _ in range(S)] for _ in range(H)]
        V_next = [0.0] * S
        for t in range(H - 1, -1, -1):
            V = [0.0] * S
            for s in range(S):
                q = []
                for a in range(A):
                    cont = sum(P[s][a][s2] * V_next[s2] for s2 in range(S)) if t < H - 1 else 0.0
                    q.append(beta * Rb[s][a] + gamma * cont)
                m = max(q)
                z = [math.exp(x - m) for x in q]
                V[s] = m + math.log(sum(z))
                for a in range(A):
                    pi[t][s][a] = z[a] / sum(z)
            V_next = V
        rho = [[0.0] * A for _ in range(S)]
        d = list(start)
        for t in range(H):
            d2 = [0.0] * S
            for s in range(S):
                for a in range(A):
                    x = d[s] * pi[t][s][a]
                    rho[s][a] += gamma**t * x
                    for s2 in range(S):
                        d2[s2] += x * P[s][a][s2]
            d = d2
        pis.append(pi)
        rhos.append(rho)
    return pis, rhos


def _check_against_loops(mdp, rew: np.ndarray, beta: float) -> None:
    from reward_privacy.planners._fast import soft_vi_occupancy

    pi, rho = soft_vi_occupancy(mdp, rew, beta)
    ref_pi, ref_rho = _loop_soft_vi_occupancy(mdp.P.tolist(), rew.tolist(), float(mdp.gamma), int(mdp.horizon),
                                              mdp.start.tolist(), beta)
    assert pi.shape == (rew.shape[0], mdp.horizon, mdp.n_states, mdp.n_actions) and rho.shape == rew.shape
    np.testing.assert_allclose(pi, np.array(ref_pi), rtol=0, atol=1e-9)
    np.testing.assert_allclose(rho, np.array(ref_rho), rtol=0, atol=1e-9 * max(1.0, float(mdp.horizon)))


@settings(max_examples=60, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 1), S=st.integers(1, 5), A=st.integers(1, 3), H=st.integers(1, 6),
       b=st.integers(1, 3), gamma=st.sampled_from([0.5, 0.9, 1.0]), density=st.sampled_from([1.0, 0.3]),
       beta=st.sampled_from([0.5, 1.0, 250.0]))
def test_fast_batched_solver_matches_loop_reference(seed, S, A, H, b, gamma, density, beta):
    """soft_vi_occupancy against a loop implementation of the soft backup and the occupancy recursion,
    on random MDPs with a random start distribution and batches of random (S, A) rewards."""
    rng = np.random.default_rng(seed)
    mdp = random_tabular_mdp(rng, n_states=S, n_actions=A, horizon=H, gamma=gamma, density=density)
    mdp = mdp.replace(start=rng.dirichlet(np.ones(S)))
    _check_against_loops(mdp, rng.normal(size=(b, S, A)), beta)


def test_fast_batched_solver_matches_loop_reference_sparse():
    """The CSR path (sparse P, as on the grids) against the same loop reference."""
    mdp = random_tabular_mdp(np.random.default_rng(9), n_states=12, n_actions=3, horizon=8, density=0.1)
    assert solvers.transition_ops(mdp).sparse
    _check_against_loops(mdp, np.random.default_rng(1).normal(size=(3, 12, 3)), 250.0)
    _check_against_loops(mdp, np.random.default_rng(2).normal(size=(2, 12, 3)), 1.0)


def test_loop_reference_catches_a_perturbed_solver(monkeypatch):
    """The comparison above has teeth: a 0.1 % error in the inverse temperature fails it."""
    import reward_privacy.planners._fast as fast

    exact = fast.soft_vi_occupancy
    monkeypatch.setattr(fast, "soft_vi_occupancy", lambda m, r, beta: exact(m, r, beta * 1.001))
    mdp = random_tabular_mdp(np.random.default_rng(3), n_states=4, n_actions=2, horizon=5)
    with pytest.raises(AssertionError):
        _check_against_loops(mdp, np.random.default_rng(4).normal(size=(2, 4, 2)), 1.0)
