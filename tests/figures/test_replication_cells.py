"""The replication cell table (paper vs ours, verdicts) and the observer-strength table, on small fixtures."""

from __future__ import annotations

import ast
import math
import sys
from pathlib import Path

import pandas as pd
import pytest

from reward_privacy import replication

REPO = Path(__file__).resolve().parents[2]
FIX = Path(__file__).with_name("fixtures")
TABLE_FILES = [FIX / f"{t}.csv" for t in replication.TABLES]


def fixture_cells(protocol: Path | None = FIX / "protocol_effects.csv") -> pd.DataFrame:
    tables = replication.read_tables(TABLE_FILES)
    return replication.cell_table(tables, replication.read_deviations(FIX / "known_deviations.yaml"),
                                  replication.read_protocol_effects(protocol))


def verdict(cells: pd.DataFrame, table: str, env: str, row: str, metric: str) -> str:
    sel = cells[(cells["table"] == table) & (cells["env"] == env) & (cells["row"] == row) & (cells["metric"] == metric)]
    assert len(sel) == 1
    return str(sel["verdict"].item())


def test_cell_table_columns_and_published_cells_only():
    cells = fixture_cells()
    assert list(cells.columns)[:9] == ["table", "env", "row", "metric", "paper", "ours", "ci_low", "ci_high", "n_seeds"]
    assert "verdict" in cells.columns
    assert len(cells) == 9  # grid/js/pearson has no published value
    assert not ((cells["row"] == "js") & (cells["metric"] == "pearson")).any()
    assert cells["diff"].dropna().tolist() == pytest.approx((cells["ours"] - cells["paper"]).dropna().tolist())


def test_verdicts_on_the_fixture():
    c = fixture_cells()
    assert verdict(c, "table3_vs_meir", "grid", "meir", "pearson") == "within"
    assert verdict(c, "table3_vs_meir", "grid", "meir", "epic") == "documented"
    assert verdict(c, "table3_vs_meir", "grid", "mm", "pearson") == "protocol"  # a miss the switch moves in
    assert verdict(c, "table3_vs_meir", "grid", "mm", "epic") == "protocol"  # short name, delta moves it out
    assert verdict(c, "table3_vs_meir", "grid", "js", "epic") == "unexplained"  # no value of ours
    assert verdict(c, "table4_anti_rewards", "grid", "w1", "pearson") == "unexplained"
    assert verdict(c, "table4_anti_rewards", "grid", "w1", "epic") == "within"  # listed, but stays inside
    lake = c[(c["table"] == "table1_vs_dqfn") & (c["metric"] == "pearson")].iloc[0]
    assert lake["verdict"] == "protocol" and bool(lake["documented"])  # protocol takes precedence
    assert lake["protocol_switch"] == "kl_skip_check" and lake["alternative"] == pytest.approx(0.02)
    assert replication.verdict_counts(c) == {"within": 3, "documented": 1, "protocol": 3, "unexplained": 2}


def test_missing_protocol_file_means_no_protocol_effects(tmp_path):
    c = fixture_cells(tmp_path / "protocol_effects.csv")
    assert replication.read_protocol_effects(tmp_path / "none.csv").empty
    assert (c["verdict"] != "protocol").all()
    assert verdict(c, "table3_vs_meir", "grid", "mm", "pearson") == "unexplained"
    assert verdict(c, "table3_vs_meir", "grid", "mm", "epic") == "within"
    assert verdict(c, "table1_vs_dqfn", "lake", "dqfn", "pearson") == "documented"
    assert (c["protocol_switch"] == "").all() and c["alternative"].isna().all()


def test_classify_edges():
    assert replication.classify(0.5, 0.6, 0.1) == ("within" if abs(0.6 - 0.5) <= 0.1 else "unexplained")
    assert replication.classify(0.5, 0.39, 0.1) == "unexplained"
    assert replication.classify(0.5, 0.39, 0.1, documented=True) == "documented"
    assert replication.classify(0.5, 0.45, 0.1, documented=True) == "within"  # documented but inside: within
    assert replication.classify(0.5, 0.45, 0.1, alternatives=[0.52]) == "within"  # no move
    assert replication.classify(0.5, 0.45, 0.1, alternatives=[float("nan"), 0.9]) == "protocol"
    assert replication.classify(0.5, float("nan"), 0.1) == "unexplained"


def test_unknown_metric_and_bad_protocol_file_raise(tmp_path):
    t = pd.DataFrame([{"table": "t", "env": "e", "algorithm": "a", "metric": "spearman", "mean": 0.1,
                       "ci_low": 0.0, "ci_high": 0.2, "n_seeds": 3, "paper": 0.2}])
    with pytest.raises(ValueError, match="spearman"):
        replication.cell_table(t)
    bad = tmp_path / "p.csv"
    bad.write_text("switch,env\nx,y\n")
    with pytest.raises(ValueError, match="missing"):
        replication.read_protocol_effects(bad)


def test_tolerance_is_the_replication_suites():
    """TOLERANCE must be the TOL of tests/replication/test_replication.py (read, not imported)."""
    tree = ast.parse((REPO / "tests" / "replication" / "test_replication.py").read_text())
    tol = next(ast.literal_eval(n.value) for n in tree.body
               if isinstance(n, ast.Assign) and any(getattr(t, "id", "") == "TOL" for t in n.targets))
    assert tol == replication.TOLERANCE


def test_committed_tables_agree_with_the_replication_suite():
    """On the committed paper tables, every cell outside the band is documented (or a protocol effect) and
    every documented cell is outside it, exactly as the suite's strict xfails require."""
    paths = [REPO / "paper_tables" / f"{t}.csv" for t in replication.TABLES]
    if not all(p.exists() for p in paths):
        pytest.fail("paper_tables/table{1,3,4}_*.csv are missing: run `make reproduce`")
    devs = replication.read_deviations(REPO / "tests" / "replication" / "known_deviations.yaml")
    cells = replication.cell_table(replication.read_tables(paths), devs,
                                   replication.read_protocol_effects(REPO / "paper_tables" / "protocol_effects.csv"))
    assert (cells["verdict"] != "unexplained").all(), cells[cells["verdict"] == "unexplained"]
    ids = {replication.cell_id(r.table, r.env, r.row, r.metric)
           for r in cells.itertuples() if r.verdict == "documented"}
    assert ids <= set(devs)
    for r in cells.itertuples():
        inside = abs(r.ours - r.paper) <= replication.TOLERANCE[r.metric]
        assert (r.verdict == "within") == (inside and r.verdict != "protocol")
        assert replication.cell_id(r.table, r.env, r.row, r.metric) in devs or r.verdict != "documented"


def test_replication_module_reads_tables_only():
    """replication must not pull in planners or observers (it only reads tables)."""
    import subprocess

    code = ("import sys, reward_privacy.replication as r; "
            "bad = [m for m in sys.modules if m.startswith(('reward_privacy.planners', 'reward_privacy.observers', "
            "'reward_privacy.baselines', 'torch'))]; print(bad); assert not bad")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


# ------------------------------------------------------------------ observer strength
def test_observer_strength_table_rows_order_and_convergence():
    s = pd.read_csv(FIX / "strength_summary.csv", keep_default_na=False, na_values=[""])
    t = replication.observer_strength_table(s)
    assert list(t[["env", "algorithm", "observer"]].itertuples(index=False, name=None)) == [
        ("grid", "meir", "mce_paper"), ("grid", "meir", "iq_learn"), ("grid", "mm_tau_kl", "mce_paper"),
        ("lake", "mm_tau_kl", "irl_max")]  # w1_linear and the observer-less row dropped
    row = t.iloc[0]
    assert (row["pearson_abs"], row["pearson_abs_ci_low"], row["pearson_abs_ci_high"]) == (0.9, 0.85, 0.95)
    assert row["fit_converged"] == 0.25 and row["n_seeds"] == 5
    iq = t.iloc[1]
    assert math.isnan(iq["fit_converged"]) and iq["n_seeds"] == 4 and iq["rollout"] == 0.8
    md = replication.observer_strength_markdown(t)
    assert md.iloc[0]["pearson_abs"] == "0.90 [0.85, 0.95]" and md.iloc[0]["fit_converged"] == "25%"
    assert md.iloc[1]["fit_converged"] == "n/a"


def test_observer_strength_table_empty_summary():
    s = pd.DataFrame(columns=["env", "algorithm", "observer", "metric", "mean", "ci_low", "ci_high", "n_seeds"])
    t = replication.observer_strength_table(s)
    assert t.empty and "fit_converged" in t.columns


def _runs(values):
    return pd.DataFrame([{"env": e, "algorithm": "meir", "observer": o, "seed": 0, "r": r, "metric": "pearson",
                          "value": v} for (e, o, r), v in values.items()])


def test_compare_runs_counts_bit_equal_values_and_the_largest_difference() -> None:
    from reward_privacy.replication import compare_runs

    a = _runs({("fl", "mce", 0.1): 0.5, ("fl", "mce", 0.2): 0.25, ("fl", "mce", 0.3): float("nan"),
               ("fr", "mce", 0.1): 0.1, ("fr", "mce", 0.2): 1.0})
    b = _runs({("fl", "mce", 0.1): 0.5, ("fl", "mce", 0.2): 0.25 + 2**-54, ("fl", "mce", 0.3): float("nan"),
               ("fr", "mce", 0.1): 0.4, ("fr", "mce", 0.2): float("nan"), ("fr", "mce", 0.9): 7.0})  # 0.9: b only
    got = compare_runs(a, b).set_index("env")
    assert got.loc["fl", "n"] == 3 and got.loc["fl", "n_equal"] == 2  # one ulp is not equal; NaN == NaN
    assert got.loc["fl", "max_abs_diff"] == 2**-54
    assert got.loc["fr", "n"] == 2 and got.loc["fr", "n_equal"] == 0 and got.loc["fr", "n_nan_mismatch"] == 1
    assert got.loc["fr", "max_abs_diff"] == pytest.approx(0.3)  # the NaN mismatch is counted, not a number
    assert compare_runs(a, a)["n_equal"].tolist() == compare_runs(a, a)["n"].tolist()
    with pytest.raises(ValueError, match="value"):
        compare_runs(a.drop(columns="value"), b)


def test_compare_cells_flags_a_cell_that_crosses_the_tolerance_band() -> None:
    from reward_privacy.replication import TOLERANCE, compare_cells

    tol = TOLERANCE["pearson"]
    row = {"env": "fl", "algorithm": "meir", "ci_low": 0.0, "ci_high": 1.0, "n_seeds": 5, "paper": 0.5}
    a = pd.DataFrame([{**row, "metric": "pearson", "mean": 0.5 + tol - 0.01},
                      {**row, "metric": "epic", "mean": 0.5}, {**row, "metric": "rollout", "mean": 0.9}])
    b = a.assign(mean=[0.5 + tol + 0.01, 0.5, 0.2])
    got = compare_cells(a, b).set_index("metric")
    assert got.loc["pearson", "flip"] and got.loc["pearson", "within_a"] and not got.loc["pearson", "within_b"]
    assert not got.loc["epic", "flip"] and got.loc["epic", "diff"] == 0.0
    assert not got.loc["rollout", "within_a"] and not got.loc["rollout", "flip"]  # no tolerance: never within
    assert got.loc["pearson", "diff"] == pytest.approx(0.02)


def test_claim_verdicts_flattens_each_claim_and_its_parts(tmp_path: Path) -> None:
    import json

    from reward_privacy.replication import claim_verdicts

    p = tmp_path / "claims.json"
    p.write_text(json.dumps({"C1": {"verdict": "fails", "per_env": {"fl": "holds", "fr": "fails"}, "per_observer": {}},
                             "C2": {"verdict": "holds"}}))
    assert claim_verdicts(p) == {"C1": "fails", "C1 per_env fl": "holds", "C1 per_env fr": "fails", "C2": "holds"}
