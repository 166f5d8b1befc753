"""benchmarks/_floor.py and bench_vs_anchor's floor entries: the replay makes the calls it says it makes,
and the bound it reports is above what a tree at its floor's cost would reach."""

from __future__ import annotations

import numpy as np
import pytest

from reward_privacy import envs, planners

BENCH = __import__("pathlib").Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture()
def floor_mod(monkeypatch):
    monkeypatch.syspath_prepend(str(BENCH))
    import _floor

    return _floor


def test_dense_products_make_h_minus_1_and_terms_minus_1_products(floor_mod) -> None:
    # P rows sum to 1, so (P 1)[0, 0] = 1; (P^T 1)[0, 0] is column 0's sum: the returned sum counts the calls
    mdp = envs.make("random_mdp", 9)
    S, A = mdp.n_states, mdp.n_actions
    Pf = np.ascontiguousarray(np.asarray(mdp.P).reshape(S * A, S))
    PfT = np.ascontiguousarray(Pf.T)
    got = floor_mod._dense_products(Pf, PfT, np.ones((S, 3)), np.ones((S * A, 3)), 7, 5)
    assert got == pytest.approx(6 * 1.0 + 4 * Pf[:, 0].sum(), rel=1e-12)


def test_fit_shape_keeps_the_fits_iteration_counts_and_replay_runs(floor_mod) -> None:
    from reward_privacy.observers import mce_paper

    mdp = envs.make("random_mdp", 9)
    ref = planners.reference(mdp)
    res = planners.plan_grid(mdp, "meir", planners.constraint_grid(ref)[:3], ref=ref)
    occ = np.stack([r.state_occupancy for r in res])
    sh = floor_mod.fit_shape(mdp, occ, [9] * 3)
    assert np.array_equal(sh.n_iter, mce_paper.fit_batch_info(mdp, occ, [9] * 3).n_iter)
    assert sh.kernel.dense and sh.phi.shape[0] == mdp.n_states
    floor_mod.replay([sh])  # every pinned call of the three runs, on their shapes


def test_floor_row_bounds_the_chain_from_above(monkeypatch) -> None:
    monkeypatch.syspath_prepend(str(BENCH))
    from bench_vs_anchor import chained_ratio, floor_row

    a = [{"cpu_s": 3.0}, {"cpu_s": 6.0}, {"cpu_s": 3.3}]  # the anchor, one slow round
    o = [{"cpu_s": 2.5}, {"cpu_s": 5.0}, {"cpu_s": 2.7}]  # ours
    f = [{"cpu_s": 1.5, "run_iterations": 10}, {"cpu_s": 3.0, "run_iterations": 10}, {"cpu_s": 1.6, "run_iterations": 10}]
    row = floor_row(37.9, 3.83, a, o, f)
    assert row["anchor_over_floor_paired"] == pytest.approx([2.0, 2.0, 3.3 / 1.6])
    assert row["floor_share_of_ours"] == pytest.approx(0.6)  # median of 0.6, 0.6, 0.593
    assert row["max_chained_ratio"] == pytest.approx(chained_ratio(37.9, 3.83, 2.0, 1.0))
    # a tree whose cell costs more than its floor reaches less than the bound
    assert chained_ratio(37.9, 3.83, np.median([x["cpu_s"] / y["cpu_s"] for x, y in zip(a, o)]), 1.0) < row["max_chained_ratio"]
