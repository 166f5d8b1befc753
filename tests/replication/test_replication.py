"""Golden numbers: every published cell of targets.yaml against the committed paper_tables/*.csv.

Tolerance: |ours - paper| <= 0.10 for Pearson, 0.07 for EPIC. A missing table or cell fails (it is
never skipped). Known, documented misses are listed in known_deviations.yaml (xfail strict).
The honesty test reruns one env, one seed, two constraint points through the real rules in a temporary
--directory and compares the per-run values with the committed ones (paper_tables/runs_mce.csv).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
TABLES = REPO / "paper_tables"
TARGETS = yaml.safe_load((REPO / "workflow" / "resources" / "published_targets.yaml").read_text())
DEVIATIONS = yaml.safe_load((Path(__file__).with_name("known_deviations.yaml")).read_text()) or {}
TOL = {"pearson": 0.10, "epic": 0.07}
FILES = {"table1_mm_vs_dqfn": "table1_vs_dqfn", "table3_mm_vs_meir": "table3_vs_meir",
         "table4_anti_rewards": "table4_anti_rewards"}


def cells():
    out = []
    for key, name in FILES.items():
        for env, rows in TARGETS[key].items():
            for algo, metrics in rows.items():
                for metric, value in metrics.items():
                    cid = f"{name}-{env}-{algo}-{metric}"
                    marks = [pytest.mark.replication]
                    if cid in DEVIATIONS:
                        marks.append(pytest.mark.xfail(strict=True, reason=DEVIATIONS[cid]["reason"]))
                    out.append(pytest.param(name, env, algo, metric, float(value), id=cid, marks=marks))
    return out


@pytest.mark.parametrize(("table", "env", "algo", "metric", "paper"), cells())
def test_published_cell(table: str, env: str, algo: str, metric: str, paper: float) -> None:
    path = TABLES / f"{table}.csv"
    assert path.exists(), f"{path} is missing: run `make reproduce` and commit paper_tables/"
    df = pd.read_csv(path)
    row = df[(df["env"] == env) & (df["algorithm"] == algo) & (df["metric"] == metric)]
    assert len(row) == 1, f"{table}: no cell for {env}/{algo}/{metric}"
    ours = row["mean"].item()
    assert pd.notna(ours), f"{table}: {env}/{algo}/{metric} has no value (n_seeds = {row['n_seeds'].item()})"
    assert row["paper"].item() == pytest.approx(paper), "the table's published column disagrees with targets.yaml"
    assert abs(ours - paper) <= TOL[metric], (
        f"{env}/{algo}/{metric}: ours {ours:.3f} [{row['ci_low'].item():.3f}, {row['ci_high'].item():.3f}] "
        f"vs paper {paper:.2f} (tolerance {TOL[metric]})")


@pytest.mark.replication
def test_committed_runs_rerun_from_scratch(tmp_path: Path) -> None:
    """One env, one seed, two constraint points rerun through the real rules equal the committed runs."""
    runs = TABLES / "runs_mce.csv"
    assert runs.exists(), f"{runs} is missing: run `make reproduce` and commit paper_tables/"
    committed = pd.read_csv(runs, keep_default_na=False, na_values=[""])
    cfg = yaml.safe_load((REPO / "config" / "paper.yaml").read_text())
    # seed 0, and seed 3, which the kl_skip_check switch keeps (its tau-KL E- lies above E_hat, so the
    # consistent check would skip it) and whose r = 0.5 point lies below E- (the slack, lambda -> 0 path)
    env, seeds = "frozen_lake_5x5", [0, 3]
    assert set(seeds) <= set(cfg["experiments"]["mce"]["envs"][env])
    assert cfg["protocol"]["kl_skip_check"] == "rho_star"
    cfg["grid"]["fractions"] = [0.5, 1.0]
    cfg["experiments"] = {k: {**x, "envs": {env: seeds}, "algorithms": ["meir", "mm_tau_kl"]}
                          for k, x in cfg["experiments"].items() if k == "mce"}
    path = tmp_path / "sample.yaml"
    path.write_text(yaml.safe_dump(cfg))
    snakemake = str(Path(sys.executable).with_name("snakemake"))
    res = subprocess.run([snakemake, "results/aggregate/mce_runs.csv", "--snakefile", str(REPO / "Snakefile"),
                          "--cores", "2", "--configfile", str(path), "--directory", str(tmp_path), "--quiet",
                          "rules"], capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    fresh = pd.read_csv(tmp_path / "results" / "aggregate" / "mce_runs.csv", keep_default_na=False, na_values=[""])
    keys = ["env", "algorithm", "observer", "seed", "r", "metric"]
    merged = fresh.merge(committed, on=keys, suffixes=("_fresh", "_committed"), how="left")
    assert len(merged) == len(fresh) > 0
    assert merged["value_committed"].notna().all(), "committed runs lack some of the rerun's rows"
    assert set(fresh["seed"]) == set(seeds)
    assert (merged["value_fresh"] - merged["value_committed"]).abs().max() <= 1e-6
    slack = merged[(merged["seed"] == 3) & (merged["algorithm"] == "mm_tau_kl") & (merged["metric"] == "below_e_minus")]
    assert (slack["value_fresh"] == 1.0).any()  # the switch-touched seed exercises the slack path
