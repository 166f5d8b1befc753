"""The beyond workbench (workflow/beyond.smk): config errors, and one smoke run of its whole DAG."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pandas as pd
import pytest
import yaml
from workflow_helpers import REPO, SNAKEMAKE

from reward_privacy.io_utils import read_json

SMOKE = REPO / "config" / "beyond_smoke.yaml"


def beyond(*args: str, cwd: Path = REPO, timeout: int = 900) -> subprocess.CompletedProcess:
    """Run the venv's snakemake on workflow/beyond.smk (this checkout's library on PYTHONPATH)."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO / "src"), os.environ.get("PYTHONPATH", "")]))
    cmd = [SNAKEMAKE, "-s", str(REPO / "workflow" / "beyond.smk"), *args]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


def _bad_config(tmp_path: Path, edit) -> Path:
    cfg = yaml.safe_load(SMOKE.read_text())
    edit(cfg)
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(cfg))
    return p


@pytest.mark.parametrize("edit, expected", [
    (lambda c: c.update(planners=["mm", "dqn"]), ["dqn", "mm", "meir"]),
    (lambda c: c.update(tasks=["cartpole"]), ["cartpole", "point_rooms"]),
    (lambda c: c.update(typo_key=1), ["typo_key"]),
    (lambda c: c["model_free"].update(mm_roundz=3), ["model_free", "mm_roundz", "mm_rounds"]),
    (lambda c: c["observer"]["airl"].update(total_timesteps=0), ["observer.airl", "total_timesteps", "0"]),
    (lambda c: c["grounding"].update(envs=["frozen_lake_5x5", "no_such_env"]), ["no_such_env", "frozen_lake_5x5"]),
], ids=["planner", "task", "top_key", "model_free_field", "airl_value", "grounding_env"])
def test_bad_config_is_a_clear_error(tmp_path, edit, expected) -> None:
    res = beyond("-n", "--configfile", str(_bad_config(tmp_path, edit)), "--directory", str(tmp_path))
    out = res.stdout + res.stderr
    assert res.returncode != 0
    for word in expected:
        assert word in out, (word, out[-2000:])


def test_profiles_dry_run(tmp_path) -> None:
    for cfg in ("beyond.yaml", "beyond_smoke.yaml"):
        res = beyond("-n", "--configfile", str(REPO / "config" / cfg), "--directory", str(tmp_path), "--quiet", "rules")
        assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]


def test_beyond_smoke_dag(tmp_path) -> None:
    """The whole beyond DAG on tiny budgets: tables with the expected rows and columns, figure, provenance."""
    res = beyond("--cores", "2", "--configfile", str(SMOKE), "--directory", str(tmp_path), "--quiet", "rules")
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    cfg = yaml.safe_load(SMOKE.read_text())
    t = pd.read_csv(tmp_path / "paper_tables" / "beyond_continuous.csv")
    expect = {(task, p, float(r)) for task in cfg["tasks"] for p in cfg["planners"] for r in cfg["fractions"]}
    assert set(zip(t["task"], t["planner"], t["r"])) == expect and len(t) == len(expect)
    for m in ("return", "pearson_abs", "epic", "rollout"):
        for s in ("mean", "low", "high"):
            assert f"{m}_{s}" in t.columns
    assert {"n_seeds", "meets_rate", "e_min_mean"} <= set(t.columns)
    assert (t["n_seeds"] == len(cfg["seeds"])).all() and t["meets_rate"].between(0, 1).all()
    assert t["pearson_abs_mean"].between(0, 1).all() and t["epic_mean"].between(0, 1).all()
    md = (tmp_path / "paper_tables" / "beyond_continuous.md").read_text()
    assert "Overall meets rate over all" in md and "Student-t" in md
    g = pd.read_csv(tmp_path / "paper_tables" / "beyond_grounding.csv")
    gcfg = cfg["grounding"]
    assert len(g) == len(gcfg["envs"]) * len(gcfg["fractions"]) * len(gcfg["seeds"])
    assert {"objective_gap_frac", "gap_ok", "return_ok", "occupancy_tv", "ppo_epic", "exact_epic"} <= set(g.columns)
    assert g["occupancy_tv"].between(0, 1).all()
    pp = pd.read_csv(tmp_path / "paper_tables" / "beyond_privacy.csv")
    assert set(pp["metric"]) == {"pearson_abs", "epic", "rollout"}
    assert set(pp["r"].astype(str)) == {f"{float(r):g}" for r in cfg["fractions"]} | {"all"}
    pr = pp[pp["metric"] == "pearson_abs"]
    n_all = len(cfg["seeds"]) * len(cfg["fractions"])
    assert list(pr["n_pairs"]) == [len(cfg["seeds"]) if r != "all" else n_all for r in pr["r"].astype(str)]
    assert "verdict" in (tmp_path / "paper_tables" / "beyond_privacy.md").read_text()
    for ext in ("pdf", "png"):
        assert (tmp_path / "figures" / f"figB_continuous.{ext}").stat().st_size > 1000
    prov = (tmp_path / "paper_tables" / "PROVENANCE_beyond.md").read_text()
    for group in ("task_reference", "task_plan", "task_observe", "grounding", "beyond_table", "figB"):
        assert f"| {group} |" in prov
    dag = read_json(tmp_path / "results" / "beyond" / "dag.json")
    assert dag["n_jobs_benchmarked"] == len(list((tmp_path / "results" / "beyond" / "benchmarks").rglob("*.tsv")))
    plan = read_json(next((tmp_path / "results" / "beyond" / "plans").rglob("plan.json")))
    assert plan["config"]["reference_steps"] == cfg["model_free"]["reference_steps"]


def test_beyond_lint_gate() -> None:
    """snakemake --lint on beyond.smk: only the conda lint (no conda channel on these machines)."""
    import re

    res = beyond("--lint", "--configfile", str(SMOKE))
    titles = set(re.findall(r"^\s+\* (.+?):\s*$", res.stdout + res.stderr, flags=re.M))
    assert titles, "the lint output format changed; no lint titles were parsed"
    assert titles <= {"Specify a conda environment or container for each rule."}, titles
