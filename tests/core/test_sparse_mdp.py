"""A TabularMDP given a sparse P (CSR (S*A, S)): validated without densifying, never densified by the
solvers, planners or observers, and equal (to the bit) to its dense twin on every path that must run.

Why bit-equal: a dense grid P with few non-zeros is already applied as CSR by ``solvers.transition_ops``;
the sparse MDP's CSR has the same canonical structure (sorted indices, no explicit zeros), and the
compiled kernels keep the summation orders of those CSR products (zero padding terms are exact zeros).
"""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
import scipy.sparse as sp

from reward_privacy import envs, planners, solvers
from reward_privacy.envs.open_grid import open_grid, open_grid_transitions
from reward_privacy.mdp import DenseTransitionsUnavailable, TabularMDP
from reward_privacy.observers import mce_exact, mce_paper
from reward_privacy.planners import exact


@pytest.fixture(scope="module")
def twins() -> tuple[TabularMDP, TabularMDP]:
    sparse = open_grid(3, side=5, slip=0.2, horizon=15)
    return sparse, sparse.densified()


def _parts(S: int = 3, A: int = 2):
    P = np.zeros((S * A, S))
    P[np.arange(S * A), (np.arange(S * A) + 1) % S] = 1.0
    return P, np.zeros(S), np.full(S, 1.0 / S)


# ------------------------------------------------------------------------ validation
def test_sparse_input_is_kept_sparse_and_read_only(twins):
    mdp, dense = twins
    assert mdp.is_sparse and not dense.is_sparse
    assert (mdp.n_states, mdp.n_actions) == (25, 4) == (dense.n_states, dense.n_actions)
    assert sp.issparse(mdp.transitions) and mdp.transitions.shape == (100, 25)
    assert mdp.nnz == dense.nnz == np.count_nonzero(dense.P)
    with pytest.raises(DenseTransitionsUnavailable, match=r"^P: .* stores its transitions sparse"):
        mdp.P
    with pytest.raises(ValueError):
        mdp.P_csr.data[0] = 0.5
    np.testing.assert_array_equal(mdp.P_csr.toarray(), dense.P.reshape(100, 25))
    assert mdp.replace(gamma=0.5).is_sparse and "CSR 100x25" in repr(mdp)


@pytest.mark.parametrize("kind", [sp.csr_matrix, sp.csr_array, sp.coo_matrix, sp.csc_matrix])
def test_any_scipy_format_is_accepted_and_canonicalised(kind):
    P, R, mu = _parts()
    Pd = P.copy()
    Pd[0] = [0.25, 0.75, 0.0]
    m = TabularMDP(kind(Pd), R, 0.9, 4, mu)
    assert isinstance(m.P_csr, sp.csr_matrix) and m.P_csr.has_sorted_indices and m.nnz == 7
    np.testing.assert_array_equal(m.densified().P, Pd.reshape(3, 2, 3))


def _with(P: np.ndarray, idx, value) -> np.ndarray:
    P = P.copy()
    P[idx] = value
    return P


@pytest.mark.parametrize(
    ("make_P", "match"),
    [
        (lambda P: sp.csr_matrix(P[:5]), r"^P: sparse shape \(5, 3\) is not allowed; expected \(S\*A, S\)"),
        (lambda P: sp.csr_matrix((0, 3)), r"^P: sparse shape \(0, 3\) is not allowed"),
        (lambda P: sp.csr_matrix(_with(_with(P, (1, 0), -0.5), (1, 2), 1.5)),
         r"^P: negative probability -0.5 at \[s, a, s2\] = \(0, 1, 0\); entries must be >= 0"),
        (lambda P: sp.csr_matrix(_with(P, (4, 2), 0.9)),
         r"^P: row P\[2, 0, :\] \(sparse row 4\) sums to 0.9, not 1 .*row-stochastic"),
        (lambda P: sp.csr_matrix(_with(P, 3, 0.0)), r"^P: row P\[1, 1, :\] \(sparse row 3\) sums to 0.0"),
        (lambda P: sp.csr_matrix(_with(P, (2, 0), np.nan)), r"^P: contains NaN or inf \(nan at \[s, a, s2\] = \(1, 0, 0\)\)"),
        (lambda P: sp.csr_matrix(_with(P, (2, 0), np.inf)), r"^P: contains NaN or inf \(inf"),
    ],
    ids=["wrong_shape", "empty", "negative", "row_sum", "empty_row", "nan", "inf"],
)
def test_bad_sparse_input_names_the_field(make_P, match):
    P, R, mu = _parts()
    with pytest.raises(ValueError, match=match):
        TabularMDP(make_P(P), R, 0.9, 4, mu)


def test_sparse_mdp_round_trips_through_npz(tmp_path, twins):
    mdp, _ = twins
    mdp.save(tmp_path / "m.npz")
    back = TabularMDP.load(tmp_path / "m.npz")
    assert back.is_sparse and back.grid_shape == (5, 5)
    for k, v in mdp.to_arrays().items():
        np.testing.assert_array_equal(back.to_arrays()[k], v, err_msg=k)


# ----------------------------------------------------------------- the open grid
def test_open_grid_is_registered_and_its_moves_are_right():
    m = envs.make("open_grid", 0, side=4, slip=0.3)
    assert m.is_sparse and m.grid_shape == (4, 4) and (m.horizon, m.gamma) == (200, 0.99)
    P = m.densified().P
    # cell (1, 1) = 5, action right (1): intended to (1, 2) = 6 with 0.7, others 0.1 each
    np.testing.assert_allclose(P[5, 1, [1, 6, 9, 4]], [0.1, 0.7, 0.1, 0.1])
    # corner 0, action up (0): up and left bounce (stay), right -> 1, down -> 4
    np.testing.assert_allclose(P[0, 0, [0, 1, 4]], [0.7 + 0.1, 0.1, 0.1])
    assert np.diff(open_grid_transitions(10, 0.2).indptr).max() == 4
    assert open_grid_transitions(3, 0.0).nnz == 36  # slip 0: one successor per (s, a)
    a, b = open_grid(7, side=6), open_grid(8, side=6)
    assert not np.array_equal(a.reward, b.reward) and np.array_equal(a.reward, open_grid(7, side=6).reward)
    with pytest.raises(ValueError, match="^slip: 1.5"):
        open_grid(0, side=3, slip=1.5)


# --------------------------------------------------------------- equal to the dense twin
def test_soft_vi_occupancy_and_solve_equal_the_dense_twin(twins):
    mdp, dense = twins
    rng = np.random.default_rng(1)
    r = rng.uniform(-1, 1, (3, 25, 4))
    a, b = solvers.soft_vi(mdp, r, inverse_temperature=7.0), solvers.soft_vi(dense, r, inverse_temperature=7.0)
    np.testing.assert_array_equal(a.policy, b.policy)
    np.testing.assert_array_equal(a.V, b.V)
    np.testing.assert_array_equal(solvers.occupancy(mdp, a.policy).state_action,
                                  solvers.occupancy(dense, b.policy).state_action)
    assert solvers.solve(mdp).expected_return == solvers.solve(dense).expected_return
    assert solvers.baseline_return(mdp) == solvers.baseline_return(dense)
    pi = solvers.uniform_policy(mdp)
    np.testing.assert_array_equal(solvers.policy_evaluation(mdp, pi), solvers.policy_evaluation(dense, pi))


def test_discounted_solvers_agree_with_the_dense_twin(twins):
    """Infinite horizon: sparse LU / CSR products against dense solves (BLAS rounding: 1e-9, not bits)."""
    mdp, dense = (m.replace(horizon=None) for m in twins)
    for f in (solvers.value_iteration_discounted, solvers.soft_vi_discounted, solvers.soft_policy_iteration):
        for x, y in zip(f(mdp), f(dense)):
            np.testing.assert_allclose(x, y, atol=1e-9, rtol=0, err_msg=f.__name__)
    pi = solvers.uniform_policy(mdp)
    np.testing.assert_allclose(solvers.occupancy_discounted(mdp, pi).state_action,
                               solvers.occupancy_discounted(dense, pi).state_action, atol=1e-10)


def test_reference_exact_mm_and_bisection_grid_equal_the_dense_twin(twins):
    mdp, dense = twins
    refs = [planners.reference(m) for m in twins]
    for f in ("e_star", "e_hat", "pi_star", "rho_star_sa", "pi_stoch", "rho_stoch_sa", "lam_stoch"):
        np.testing.assert_array_equal(getattr(refs[0], f), getattr(refs[1], f), err_msg=f)
    grid = planners.constraint_grid(refs[0])
    outs = [planners.plan_grid(m, "mm", grid, ref=ref, anti_reward="tau_kl") for m, ref in zip(twins, refs)]
    for a, b in zip(*outs):
        assert a.lam == b.lam and a.expected_return == b.expected_return
        np.testing.assert_array_equal(a.state_action_occupancy, b.state_action_occupancy)
        assert a.diagnostics["exact_objective"] == b.diagnostics["exact_objective"]
    r_minus = np.random.default_rng(2).uniform(0, 1, (25, 4))
    ex = [exact.solve(m, r_minus, grid[1:]) for m in twins]
    for f in ("objective", "bound", "lam", "weight", "e_low", "e_high", "steps"):
        np.testing.assert_array_equal(getattr(ex[0], f), getattr(ex[1], f), err_msg=f)
    assert np.all(ex[0].certificate < 1e-8)
    pl = [planners.plan_grid(m, "mm", grid[6:7], ref=ref, anti_reward="tau_kl", method="exact")[0]
          for m, ref in zip(twins, refs)]
    np.testing.assert_array_equal(pl[0].policy, pl[1].policy)
    np.testing.assert_array_equal(pl[0].state_action_occupancy, pl[1].state_action_occupancy)


def test_exact_dp_kernels_equal_the_numpy_dp():
    """Both compiled forms (state-union for <= 4 successors per state, plain CSR otherwise) against the
    numpy DP of the dense twin, with a random sparse P of up to 6 successors per state."""
    rng = np.random.default_rng(3)
    S, A, H = 30, 3, 12
    P = np.zeros((S, A, S))
    for s in range(S):
        for a in range(A):
            nxt = rng.choice(S, size=rng.integers(1, 4), replace=False)
            P[s, a, nxt] = rng.dirichlet(np.ones(nxt.size))
    dense = TabularMDP(P, rng.uniform(-1, 1, S), 0.95, H, np.full(S, 1.0 / S))
    mdp = dense.replace(P=sp.csr_matrix(P.reshape(S * A, S)))
    assert exact._union4(mdp) is None  # more than 4 successors per state: the CSR kernel
    grid_mdp = open_grid(4, side=5, horizon=H)
    # a ring with 3 actions (left, stay, right; slip to the neighbours): the state-union kernel's
    # general-A branch; integer rewards and anti-rewards make ties, which go to the lowest action
    ring = np.zeros((S, 3, S))
    for s in range(S):
        for a, step in enumerate((-1, 0, 1)):
            ring[s, a, (s + step) % S] += 0.8
            ring[s, a, (s - 1) % S] += 0.1
            ring[s, a, (s + 1) % S] += 0.1
    ring_mdp = TabularMDP(sp.csr_matrix(ring.reshape(S * 3, S)), rng.integers(0, 2, S).astype(float), 0.95, H,
                          np.full(S, 1.0 / S))
    assert exact._union4(ring_mdp) is not None and ring_mdp.n_actions == 3
    for m, tie in ((mdp, False), (grid_mdp, False), (ring_mdp, True)):
        d = m.densified()
        rm = (rng.integers(0, 2, (m.n_states, m.n_actions)).astype(float) if tie
              else rng.uniform(0, 1, (m.n_states, m.n_actions)))
        lams = np.array([0.0, 0.7, 3.0, 250.0])
        a, b = exact._dp(m, m.reward_sa, rm, lams, keep_actions=True), exact._dp(d, d.reward_sa, rm, lams, keep_actions=True)
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y)
    assert exact._union4(grid_mdp) is not None


def test_mce_paper_and_mce_exact_equal_the_dense_twin(twins):
    mdp, dense = twins
    occ = solvers.solve(mdp, inverse_temperature=1.0).state_occupancy
    demo = np.stack([occ, occ[::-1]])
    fits = [mce_paper.fit_batch(m, demo, [0, 1], max_iter=30, linf_eps=0.0, grad_l2_eps=0.0) for m in twins]
    np.testing.assert_array_equal(fits[0], fits[1])
    with pytest.raises(ValueError, match="^kernel: False for the sparse MDP"):
        mce_paper.fit_batch(mdp, demo, [0, 1], max_iter=2, kernel=False)
    th = [mce_exact.fit(m, occ, max_iter=20)[0] for m in twins]
    np.testing.assert_array_equal(th[0], th[1])


def test_mce_exact_refuses_a_hessian_above_its_budget(monkeypatch, twins):
    mdp, _ = twins
    assert mce_exact.hessian_bytes(mdp) == 8 * 16 * 29 * 25
    monkeypatch.setattr(mce_exact, "MAX_HESSIAN_BYTES", 1000)
    occ = solvers.solve(mdp, inverse_temperature=1.0).state_occupancy
    with pytest.raises(ValueError, match=r"^method: 'newton' on MDP .* S = 25, H = 15 needs .* use method='lbfgs'"):
        mce_exact.fit(mdp, occ)
    theta, diag = mce_exact.fit(mdp, occ, method="lbfgs", max_iter=5)  # no S x S: no limit
    assert theta.shape == (25,)


# ------------------------------------------------------------------- never densified
def test_large_sparse_mdp_runs_without_a_dense_transition_array(monkeypatch):
    """10^4 states: the dense (S, A, S) would be 3.2 GB and S x S 800 MB; nothing near it is allocated
    (tracemalloc peak), and asking for the dense P would raise."""
    mdp = open_grid(0, side=100, horizon=20)
    S, A, H = mdp.n_states, mdp.n_actions, mdp.horizon
    monkeypatch.setattr(sp.csr_matrix, "toarray", lambda *a, **k: pytest.fail("toarray on the transitions"))
    monkeypatch.setattr(sp.csr_matrix, "todense", lambda *a, **k: pytest.fail("todense on the transitions"))
    tracemalloc.start()
    try:
        pi = solvers.soft_vi(mdp, inverse_temperature=250.0).policy
        occ = solvers.occupancy(mdp, pi, stationary=False)
        ex = exact.solve(mdp, np.zeros((S, A)) + mdp.reward_sa[:, ::-1], [solvers.baseline_return(mdp)])
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert occ.state.shape == (S,) and np.isfinite(ex.objective[0])
    assert peak < 4 * (8 * H * S * A), peak  # a few (H, S, A) float64 arrays: the policy and its temporaries
    assert peak < 8 * S * S / 4


def test_mce_kernel_builds_its_successors_from_the_csr(monkeypatch):
    """LearnerOccupancy (and its reachability search) on a 10^4-state sparse grid: no S x S array."""
    from reward_privacy.observers import _mce_kernel

    mdp = open_grid(0, side=100, horizon=5)
    monkeypatch.setattr(_mce_kernel, "_reach_closed", lambda *a: pytest.fail("dense reachability"))
    tracemalloc.start()
    try:
        k = _mce_kernel.LearnerOccupancy(mdp.transitions, mdp.start, mdp.gamma, mdp.horizon, n_actions=4)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert k.live.all() and k.nxt.shape == (4 * mdp.n_states, 4) and not k.dense
    assert peak < 8 * mdp.n_states**2 / 20, peak
