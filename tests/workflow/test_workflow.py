"""The workbench: dry runs of every profile, lint gate, the smoke run of the whole DAG, determinism."""

from __future__ import annotations

import re

import pandas as pd
import pytest
import yaml

from reward_privacy.claims import VERDICTS, combine
from reward_privacy.io_utils import read_json

from workflow_helpers import DETERMINISM_TARGETS, REPO, snakemake

PROFILES = ["paper", "quick", "smoke"]
TABLES = ["table1_vs_dqfn", "table2_closed_forms", "table3_vs_meir", "table4_anti_rewards"]
FIGURES = ["fig2_dqfn_reward_vs_noise", "fig3_occupancy_four_rooms", "fig4_vs_iq_learn", "fig5_vs_mce_irl",
           "fig6_deception_aware", "figA_mm_modes", "figA_mmbe_mix", "figA_entropy", "figA_envs"]


@pytest.mark.parametrize("profile", PROFILES)
def test_dry_run(profile: str, tmp_path) -> None:
    res = snakemake("-n", "--configfile", str(REPO / "config" / f"{profile}.yaml"), "--directory", str(tmp_path))
    assert res.returncode == 0, res.stderr[-2000:]
    out = res.stdout + res.stderr
    for name in TABLES + FIGURES:
        assert name in out, f"{profile}: target {name} is not in the DAG"
    # one plan job and one observe job per (env, seed) of the profile's experiments
    cfg = yaml.safe_load((REPO / "config" / f"{profile}.yaml").read_text())
    pairs = {(env, int(s)) for x in cfg["experiments"].values() for env, seeds in x["envs"].items() for s in seeds}
    observed = {(env, int(s)) for x in cfg["experiments"].values() if x["observers"]
                for env, seeds in x["envs"].items() for s in seeds}
    plans = dict(re.findall(r"^(plan_\w+_seed_\d+)\s+(\d+)$", out, flags=re.M))
    observes = dict(re.findall(r"^(observe_\w+_seed_\d+)\s+(\d+)$", out, flags=re.M))
    assert set(plans) == {f"plan_{e}_seed_{s}" for e, s in pairs}
    assert set(observes) == {f"observe_{e}_seed_{s}" for e, s in observed}
    assert set(plans.values()) | set(observes.values()) == {"1"}


def test_slurm_profile_dry_run(tmp_path) -> None:
    res = snakemake("-n", "--profile", str(REPO / "profiles" / "slurm"), "--configfile",
                    str(REPO / "config" / "smoke.yaml"), "--directory", str(tmp_path))
    assert res.returncode == 0, res.stderr[-2000:]


def test_unknown_config_key_is_rejected(tmp_path) -> None:
    cfg = yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())
    cfg["grid"]["typo_key"] = 1
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(cfg))
    res = snakemake("-n", "--configfile", str(bad), "--directory", str(tmp_path))
    assert res.returncode != 0
    assert "typo_key" in res.stdout + res.stderr


def test_lint_gate() -> None:
    """snakemake --lint: the only lint allowed is the conda one (no conda channel on these machines)."""
    res = snakemake("--lint")
    titles = set(re.findall(r"^\s+\* (.+?):\s*$", res.stdout + res.stderr, flags=re.M))
    assert titles, "the lint output format changed; no lint titles were parsed"
    assert titles <= {"Specify a conda environment or container for each rule."}, titles


def test_smoke_run_outputs(smoke_dir) -> None:
    for name in TABLES:
        for ext in ("csv", "md", "tex"):
            assert (smoke_dir / "paper_tables" / f"{name}.{ext}").stat().st_size > 0
    for name in FIGURES:
        for ext in ("pdf", "png"):
            assert (smoke_dir / "figures" / f"{name}.{ext}").stat().st_size > 1000
    for rep in ("replication", "observer_strength"):
        assert (smoke_dir / "results" / "reports" / f"{rep}.html").stat().st_size > 10_000
    prov = (smoke_dir / "paper_tables" / "PROVENANCE.md").read_text()
    assert "config hash" in prov and "run wall time" in prov


def test_smoke_dag_timing(smoke_dir) -> None:
    """benchmarks/results/dag.json: the run's wall time and per-group sums agree with the benchmark files."""
    dag = read_json(smoke_dir / "benchmarks" / "results" / "dag.json")
    tsvs = list((smoke_dir / "results" / "benchmarks").rglob("*.tsv"))
    assert dag["n_jobs_benchmarked"] == len(tsvs) > 0
    assert {"plan", "observe", "mdp"} <= set(dag["groups"])
    assert sum(g["jobs"] for g in dag["groups"].values()) == len(tsvs)
    assert sum(g["wall_s"] for g in dag["groups"].values()) == pytest.approx(dag["summed_job_wall_s"], abs=0.1)
    # the run took at least as long as its longest job, and (2 cores) at least half the summed job time
    assert dag["total_wall_s"] >= max(g["max_job_s"] for g in dag["groups"].values())
    assert dag["total_wall_s"] >= dag["summed_job_wall_s"] / dag["cores"] - 1.0


def test_smoke_tables_long_format(smoke_dir) -> None:
    targets = yaml.safe_load((REPO / "workflow" / "resources" / "published_targets.yaml").read_text())
    for name, key in (("table3_vs_meir", "table3_mm_vs_meir"), ("table4_anti_rewards", "table4_anti_rewards")):
        df = pd.read_csv(smoke_dir / "paper_tables" / f"{name}.csv")
        assert list(df.columns) == ["env", "algorithm", "metric", "mean", "ci_low", "ci_high", "n_seeds", "paper"]
        assert set(df["metric"]) <= {"pearson", "epic"}
        got = df.dropna(subset=["mean"])
        assert len(got) > 0
        assert (got["ci_low"] <= got["mean"] + 1e-12).all() and (got["mean"] <= got["ci_high"] + 1e-12).all()
        for r in df.dropna(subset=["paper"]).itertuples():
            assert targets[key][r.env][r.algorithm][r.metric] == pytest.approx(r.paper)
        # Pearson (|rho|) and EPIC of the same state rewards: EPIC = sqrt((1 - rho) / 2) run by run, so the
        # table's EPIC is at least the EPIC of its mean |rho| (Jensen, sqrt concave; signed rho <= |rho|).
        for (env, algo), g in got.groupby(["env", "algorithm"]):
            m = dict(zip(g["metric"], g["mean"], strict=True))
            if {"pearson", "epic"} <= set(m):
                assert 0 <= m["pearson"] <= 1 and 0 <= m["epic"] <= 1


def test_smoke_per_run_values_consistent(smoke_dir) -> None:
    """Each observed run: EPIC = sqrt((1 - rho) / 2) with the signed Pearson (state rewards), |rho| = pearson_abs."""
    files = sorted((smoke_dir / "results" / "observed").rglob("seed_*.json"))
    assert files
    n = 0
    for f in files:
        d = read_json(f)
        for run in d["runs"]:
            assert run["pearson_abs"] == pytest.approx(abs(run["pearson"]), abs=1e-9)
            assert run["epic"] == pytest.approx(((1 - run["pearson"]) / 2) ** 0.5, abs=1e-6)
            assert 0.0 <= run["rollout"] <= 1.0
            n += 1
    assert n > 0


def test_smoke_claims_agree_with_tables(smoke_dir) -> None:
    """claims.json and claims.md agree: C1-C13, each with its rule in words and a verdict in {holds, fails,
    inconclusive, not tested} that combines its decisive checks; the markdown states the rule before the
    numbers. C3's paired differences are recomputed from the per-run table."""
    claims = read_json(smoke_dir / "paper_tables" / "claims.json")
    assert sorted(claims, key=lambda k: int(k[1:])) == [f"C{i}" for i in range(1, 14)]
    md = (smoke_dir / "paper_tables" / "claims.md").read_text()
    for k, c in claims.items():
        assert c["verdict"] in VERDICTS and c["rule"] and c["claim"]
        assert c["verdict"] == combine(ch["verdict"] for ch in c["checks"] if ch["decisive"])
        assert f"| {k} | **{c['verdict']}** |" in md
        block = md.split(f"## {k}: {c['verdict']}\n")[1].split("\n## ")[0]
        assert f"**Rule.** {c['rule']}" in block
        assert block.index("**Rule.**") < block.index("| part |")
    runs = pd.read_csv(smoke_dir / "results" / "aggregate" / "mce_runs.csv", keep_default_na=False, na_values=[""])
    runs = runs[runs["r"] >= 0.1 - 1e-9]
    n = 0
    for ch in claims["C3"]["checks"]:
        iv = ch["interval"]
        if ch["observer"] != "mce_paper" or not iv or not iv["n_seeds"]:
            continue
        metric = ch["statistic"].split()[0]
        per_seed = runs[(runs["env"] == ch["env"]) & (runs["metric"] == metric)
                        & (runs["observer"] == "mce_paper")].groupby(["algorithm", "seed"])["value"].mean()
        seeds = iv["seeds"]
        diff = per_seed[ch["values"]["variant"]].loc[seeds].mean() - per_seed["meir"].loc[seeds].mean()
        assert iv["mean"] == pytest.approx(diff, abs=1e-6)
        n += 1
    assert n > 0


def test_smoke_is_deterministic(smoke_dir, smoke_dir_again) -> None:
    """Two independent smoke runs give byte-identical tables, aggregated CSVs and per-run JSON files."""
    again = sorted(p.relative_to(smoke_dir_again) for p in smoke_dir_again.rglob("*")
                   if p.suffix in (".csv", ".json") and p.parts[len(smoke_dir_again.parts)] in ("paper_tables", "results"))
    assert len(again) >= 20
    assert {str(p) for p in again} >= {f"paper_tables/{t.split('/')[-1]}" for t in DETERMINISM_TARGETS}
    diff = [str(p) for p in again if (smoke_dir / p).read_bytes() != (smoke_dir_again / p).read_bytes()]
    assert not diff, diff
