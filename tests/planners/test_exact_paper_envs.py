"""The exact MM solver never fails on the paper's environments: every (env, seed) of the paper profile,
tau-KL anti-reward, the 11 constraint points, through ``plan_grid(method="exact")``."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "benchmarks"))  # the script imports its folder's _results, as when run
_spec = importlib.util.spec_from_file_location("bench_exact_all", REPO / "benchmarks" / "bench_exact_all.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)  # type: ignore[union-attr]

PAIRS = bench.paper_pairs()


def test_pairs_cover_the_profile():
    envs = {e for e, _ in PAIRS}
    assert envs == {"random_mdp", "random_mdp_a4", "frozen_lake_5x5", "frozen_lake_10x10", "four_rooms_9x9",
                    "four_rooms_13x13", "cyber_security"}
    assert len(PAIRS) == 53


@pytest.mark.slow
@pytest.mark.parametrize("key,seed", PAIRS)
def test_exact_succeeds_feasible_and_certified(key, seed):
    r = bench.run_pair(key, seed, repeats=0)
    assert r["converged"], r
    assert r["min_rel_slack"] >= -bench.FEAS_TOL, r  # return >= E_min - 1e-9 max(1, |E_min|)
    assert r["min_cert_rel_dual"] >= -bench.CERT_TOL, r  # weak duality: bound >= objective
    assert r["max_cert_rel_dual"] <= bench.CERT_TOL, r  # the dual bound proves the objective optimal
