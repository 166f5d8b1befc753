"""The committed beyond-the-paper outputs (``make beyond``): complete, self-consistent, and meeting E_min.

Reads ``paper_tables/beyond_*`` as committed; nothing is rerun. The per-run meets flags are recomputed
from the returns (mean >= E_min - 2 se), the table's intervals from the per-run values, and the rate of
runs meeting E_min must be at least 0.9 over all committed runs.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from reward_privacy import beyond

ROOT = Path(__file__).resolve().parents[2]
TABLES = ROOT / "paper_tables"
CFG = yaml.safe_load((ROOT / "config" / "beyond.yaml").read_text())
RUNS = TABLES / "beyond_continuous_runs.csv"

pytestmark = pytest.mark.skipif(not RUNS.exists(), reason="no committed beyond profile")


@pytest.fixture(scope="module")
def runs() -> pd.DataFrame:
    return pd.read_csv(RUNS)


def test_every_configured_run_is_there_once(runs):
    want = {(t, p, float(r), int(s)) for t in CFG["tasks"] for p in CFG["planners"] for r in CFG["fractions"]
            for s in CFG["seeds"]}
    got = list(zip(runs["task"], runs["planner"], runs["fraction"].astype(float), runs["seed"].astype(int)))
    assert len(got) == len(set(got)) and set(got) == want
    assert len(CFG["seeds"]) >= 3 and sorted(CFG["fractions"]) == [0.25, 0.5, 0.75]


def test_meets_flags_follow_from_the_returns_and_the_rate_is_at_least_0_9(runs):
    recomputed = runs["return_mean"] >= runs["e_min"] - 2.0 * runs["return_se"]
    assert (recomputed == runs["meets"].astype(bool)).all()
    shortfall = np.maximum(0.0, runs["e_min"] - 2.0 * runs["return_se"] - runs["return_mean"])
    np.testing.assert_allclose(runs["shortfall"], shortfall, atol=1e-9)
    assert runs["meets"].astype(bool).mean() >= 0.9


def test_table_rows_are_the_runs_aggregated(runs):
    table = pd.read_csv(TABLES / "beyond_continuous.csv")
    assert (table["n_seeds"] == len(CFG["seeds"])).all()
    for row in table.itertuples(index=False):
        sel = runs[(runs["task"] == row.task) & (runs["planner"] == row.planner) & (runs["fraction"] == row.r)]
        for metric, col in (("return", "return_mean"), ("pearson_abs", "pearson_abs"), ("epic", "epic")):
            m, lo, hi, _ = beyond.t_interval(sel[col])
            assert getattr(row, f"{metric}_mean") == pytest.approx(m, rel=1e-9)
            assert getattr(row, f"{metric}_low") == pytest.approx(lo, rel=1e-9, abs=1e-12)
            assert getattr(row, f"{metric}_high") == pytest.approx(hi, rel=1e-9, abs=1e-12)
        assert row.meets_rate == pytest.approx(sel["meets"].astype(bool).mean())
    assert ((table["pearson_abs_mean"] >= 0) & (table["pearson_abs_mean"] <= 1)).all()


def test_paired_privacy_table_is_recomputed_from_the_runs(runs):
    committed = pd.read_csv(TABLES / "beyond_privacy.csv")
    again = beyond.paired_privacy(runs.to_dict("records"))
    assert list(committed["verdict"]) == list(again["verdict"])
    np.testing.assert_allclose(committed["advantage_mean"], again["advantage_mean"], rtol=1e-9, atol=1e-12)


def test_grounding_table_covers_its_grid_and_its_checks_follow_from_its_numbers():
    g = pd.read_csv(TABLES / "beyond_grounding.csv")
    gc = CFG["grounding"]
    assert len(g) == len(gc["envs"]) * len(gc["fractions"]) * len(gc["seeds"])
    for row in g.itertuples(index=False):
        if isinstance(row.skipped, str):
            continue
        chk = beyond.grounding_checks(e_exact_anti=row.e_exact_anti, e_ppo_anti=row.e_ppo_anti,
                                      e_pistar_anti=row.e_pistar_anti, e_ppo=row.e_ppo, e_min=row.e_min,
                                      e_star=row.e_star, e_hat=row.e_hat)
        assert bool(chk["gap_ok"]) == bool(row.gap_ok) and bool(chk["return_ok"]) == bool(row.return_ok)
        assert 0.0 <= row.occupancy_tv <= 1.0 and math.isfinite(row.objective_gap_frac)


def test_provenance_records_the_run():
    text = (TABLES / "PROVENANCE_beyond.md").read_text()
    for group in ("task_reference", "task_plan", "task_observe", "grounding"):
        assert f"| {group} |" in text
    for ext in ("pdf", "png"):
        assert (ROOT / "figures" / f"figB_continuous.{ext}").stat().st_size > 1000
