"""The beyond workbench's pure pieces: visitation histogram, grounding tolerance rule, aggregation, provenance."""

from __future__ import annotations

import math
import os
import subprocess
import time

import numpy as np
import pytest
from scipy import stats as st

from reward_privacy import beyond, experiments
from reward_privacy.run_provenance import collect, dirty_paths, group_table, host_info, job_table, provenance_markdown


# ------------------------------------------------------------------ histogram
def test_visitation_histogram_mass_is_the_number_of_states(rng):
    s = rng.uniform(0, 1, size=(1234, 2))
    counts, e0, e1 = beyond.visitation_histogram(s, bins=50)
    assert counts.shape == (50, 50) and e0.shape == e1.shape == (51,)
    assert counts.sum() == 1234
    # the bins are x0 (rows) by x1 (columns): a point at (0.01, 0.99) lands in cell (0, 49)
    c, _, _ = beyond.visitation_histogram(np.array([[0.01, 0.99]]), bins=50)
    assert c[0, 49] == 1 and c.sum() == 1


def test_visitation_histogram_rejects_bad_input():
    with pytest.raises(ValueError, match="states"):
        beyond.visitation_histogram(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="bins"):
        beyond.visitation_histogram(np.zeros((3, 2)), bins=0)


def test_total_variation_normalises_first():
    assert beyond.total_variation([1, 1], [5, 5]) == 0.0
    assert beyond.total_variation([1, 0], [0, 3]) == pytest.approx(1.0)
    assert beyond.total_variation([3, 1], [1, 1]) == pytest.approx(0.25)


# ------------------------------------------------------------------ grounding tolerance rule
def _checks(**kw):
    base = dict(e_exact_anti=10.0, e_ppo_anti=9.5, e_pistar_anti=0.0, e_ppo=5.0, e_min=5.0, e_star=10.0, e_hat=0.0)
    return beyond.grounding_checks(**{**base, **kw})


def test_grounding_rule_on_made_up_numbers():
    ok = _checks()
    assert ok["objective_gap_frac"] == pytest.approx(0.05) and ok["gap_ok"] and ok["return_ok"] and ok["passed"]
    # gap (10 - 8.9) / 10 = 0.11 > 0.10: fails; exactly 0.10 passes
    assert not _checks(e_ppo_anti=8.9)["gap_ok"]
    assert _checks(e_ppo_anti=9.0)["gap_ok"]
    # return floor E_min - 0.05 (E* - E_hat) = 5 - 0.5 = 4.5
    r = _checks(e_ppo=4.49)
    assert r["return_floor"] == pytest.approx(4.5) and not r["return_ok"] and not r["passed"]
    assert _checks(e_ppo=4.5)["return_ok"]
    # PPO above the exact optimum (a negative gap, e.g. by falling short of E_min) passes the gap check
    assert _checks(e_ppo_anti=10.5)["objective_gap_frac"] == pytest.approx(-0.05)
    # no span between the exact MM and pi*: the fraction is undefined and the check fails
    z = _checks(e_pistar_anti=10.0)
    assert math.isnan(z["objective_gap_frac"]) and not z["gap_ok"]


# ------------------------------------------------------------------ aggregation
def _runs():
    out = []
    for planner, rets, meets in (("mm", [1.0, 2.0, 4.0], [True, False, True]), ("meir", [3.0, 3.0, 3.0], [True] * 3)):
        for seed, (ret, m) in enumerate(zip(rets, meets)):
            out.append({"task": "point_rooms", "planner": planner, "fraction": 0.5, "seed": seed, "return_mean": ret,
                        "e_min": 2.0 + seed, "meets": m, "pearson_abs": 0.1 * (seed + 1), "epic": None if seed == 2 else 0.5,
                        "rollout": 0.2})
    return out


def test_continuous_table_intervals_and_meets_rate():
    t = beyond.continuous_table(_runs())
    assert list(t["planner"]) == ["meir", "mm"] and len(t) == 2
    mm = t[t["planner"] == "mm"].iloc[0]
    v = np.array([1.0, 2.0, 4.0])
    half = st.t.ppf(0.975, 2) * v.std(ddof=1) / math.sqrt(3)
    assert mm["return_mean"] == pytest.approx(7 / 3)
    assert mm["return_low"] == pytest.approx(7 / 3 - half) and mm["return_high"] == pytest.approx(7 / 3 + half)
    assert mm["meets_rate"] == pytest.approx(2 / 3) and mm["n_seeds"] == 3
    assert mm["e_min_mean"] == pytest.approx(3.0)
    # a missing value is left out of its interval (two seeds of EPIC, both 0.5: zero width)
    assert mm["epic_mean"] == mm["epic_low"] == mm["epic_high"] == pytest.approx(0.5)
    meir = t[t["planner"] == "meir"].iloc[0]
    assert meir["return_low"] == meir["return_high"] == 3.0 and meir["meets_rate"] == 1.0
    assert beyond.meets_rate(_runs()) == pytest.approx(5 / 6)


def test_t_interval_edge_cases():
    assert beyond.t_interval([2.0]) == (2.0, 2.0, 2.0, 1)
    m, lo, hi, n = beyond.t_interval([])
    assert n == 0 and math.isnan(m)
    assert beyond.t_interval([1.0, float("nan"), 3.0])[3] == 2


def test_continuous_runs_joins_plans_and_observations_and_markdown_footer():
    plans = [{"task": "point_rooms", "planner": p, "fraction": 0.5, "seed": 0,
              "summary": {"return_mean": 1.0, "return_se": 0.1, "e_min": 0.5, "meets": p == "mm", "shortfall": 0.0,
                          "diagnostics": {"e_star": 2.0, "e_hat": 0.0}}} for p in ("mm", "meir")]
    observed = [{"task": "point_rooms", "planner": "mm", "fraction": 0.5, "seed": 0, "pearson_abs": 0.3, "epic": 0.6,
                 "rollout": 0.1, "rollout_unclipped": 0.1}]
    runs = beyond.continuous_runs(plans, observed)
    assert [r["planner"] for r in runs] == ["meir", "mm"]
    assert runs[1]["pearson_abs"] == 0.3 and runs[0]["pearson_abs"] is None
    md = beyond.continuous_markdown(beyond.continuous_table(runs), runs)
    assert "Overall meets rate over all 2 runs: 1/2 = 0.5." in md and "Student-t" in md


def test_grounding_table_rows_and_markdown():
    recs = [{"env": "frozen_lake_5x5", "r": r, "seed": 0, "e_min": 1.0, "e_ppo": 1.0, "e_exact": 1.0,
             **_checks(e_ppo_anti=9.0 if r < 0.5 else 5.0)} for r in (0.9, 0.3)]
    g = beyond.grounding_table(recs)
    assert list(g["r"]) == [0.3, 0.9] and list(g.columns) == list(beyond.GROUNDING_COLUMNS)
    md = beyond.grounding_markdown(g)
    assert "| pass | pass |" in md and "| FAIL | pass |" in md  # r = 0.3 passes both; r = 0.9 fails the gap


# ------------------------------------------------------------------ config overrides
def test_config_overrides_name_the_field_and_what_is_allowed():
    with pytest.raises(ValueError, match=r"model_free: field\(s\) \['mm_roundz'\].*allowed:.*mm_rounds"):
        experiments.model_free_config({"mm_roundz": 3})
    with pytest.raises(ValueError, match="model_free: mm_rounds: 0"):
        experiments.model_free_config({"mm_rounds": 0})
    with pytest.raises(ValueError, match=r"observer.airl: field\(s\) \['steps'\]"):
        experiments.airl_config({"steps": 3})
    assert experiments.model_free_config({"sac_net_arch": [8, 8]}).sac_net_arch == (8, 8)
    assert experiments.sac_learner({"total_timesteps": 5}).total_timesteps == 5


# ------------------------------------------------------------------ provenance
def test_provenance_from_benchmark_files(tmp_path):
    root = tmp_path / "bench"
    for group, s, cpu in (("a", 2.0, 1.5), ("a", 3.0, 2.5), ("b", 1.0, 0.5)):
        d = root / group
        d.mkdir(parents=True, exist_ok=True)
        f = d / f"job{len(list(d.iterdir()))}.tsv"
        f.write_text(f"s\th:m:s\tcpu_time\n{s}\t0:00:0{int(s)}\t{cpu}\n")
    jobs = job_table(root)
    g = group_table(jobs)
    assert list(g["group"]) == ["a", "b"] and list(g["jobs"]) == [2, 1]
    assert g.iloc[0]["cpu_s"] == pytest.approx(4.0) and g.iloc[0]["max_job_s"] == 3.0
    p = collect(tmp_path, root)
    assert 0 <= time.time() - os.path.getmtime(root / "a" / "job0.tsv") <= p.span + 1
    md = provenance_markdown("# T", p, "abc", 2, {"k": 1})
    assert md.startswith("# T\n") and "| a | 2 | 5.0 | 4.0 | 3.0 |" in md and "summed job wall time: 6 s" in md
    assert "k: 1" in md and "- host: not recorded" in md
    host = host_info()
    assert host["logical_cpus"] >= 1 and host["torch_cpu_capability"] in ("DEFAULT", "AVX2", "AVX512", "ZVECTOR", "VSX")
    md = provenance_markdown("# T", p, "abc", 2, {"k": 1}, host)
    assert f"- host: {host['cpu_model']}, {host['logical_cpus']} logical CPUs; torch kernels {host['torch_cpu_capability']}" in md


def test_provenance_counts_dirty_files_outside_the_run_outputs(tmp_path):
    def git(*a):
        subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *a], cwd=tmp_path, check=True,
                       capture_output=True)

    (tmp_path / "paper_tables").mkdir()
    (tmp_path / "src").mkdir()
    (tmp_path / "paper_tables" / "t.md").write_text("a\n")
    (tmp_path / "src" / "m.py").write_text("a\n")
    git("init", "-q")
    git("add", ".")
    git("commit", "-qm", "c")
    (tmp_path / "bench" / "g").mkdir(parents=True)
    (tmp_path / "bench" / "g" / "j.tsv").write_text("s\th:m:s\tcpu_time\n1.0\t0:00:01\t1.0\n")
    (tmp_path / "paper_tables" / "t.md").write_text("b\n")  # written by the run
    p = collect(tmp_path, tmp_path / "bench", outputs=("paper_tables/", "bench/"))
    assert p.dirty == 2 and p.dirty_other == ()  # the table and the untracked benchmark file
    assert "dirty files: 2, all of them written by this run" in provenance_markdown("# T", p, "h", 2, {})
    (tmp_path / "src" / "m.py").write_text("b\n")  # an edit the run did not make
    p = collect(tmp_path, tmp_path / "bench", outputs=("paper_tables/", "bench/"))
    assert p.dirty == 3 and p.dirty_other == ("src/m.py",)
    assert "of which 1 not written by this run: src/m.py" in provenance_markdown("# T", p, "h", 2, {})
    assert dirty_paths(' M a b.txt\nR  old -> new\n?? "q x"\n') == ["a b.txt", "new", "q x"]


def _pair_runs(mm_pearson, meir_pearson, fracs=(0.25, 0.5)):
    runs = []
    for f in fracs:
        for s, (a, b) in enumerate(zip(mm_pearson, meir_pearson, strict=True)):
            runs.append({"task": "t", "planner": "mm", "fraction": f, "seed": s, "pearson_abs": a,
                         "epic": 1.0 - a, "rollout": a})
            runs.append({"task": "t", "planner": "meir", "fraction": f, "seed": s, "pearson_abs": b,
                         "epic": 1.0 - b, "rollout": b})
    return runs


def test_paired_privacy_orients_every_metric_so_positive_favours_mm():
    """MM's |Pearson| is 0.3 below MEIR's on every seed (EPIC 0.3 above): the advantage is +0.3 on all
    three metrics, the interval excludes 0 and MM wins every pair; swapping the planners flips it."""
    runs = _pair_runs([0.1, 0.2, 0.3, 0.4, 0.5, 0.6], [0.4, 0.5, 0.6, 0.7, 0.8, 0.9])
    t = beyond.paired_privacy(runs)
    assert set(t["r"]) == {"0.25", "0.5", "all"} and set(t["metric"]) == {"pearson_abs", "epic", "rollout"}
    assert np.allclose(t["advantage_mean"], 0.3) and (t["verdict"] == "MM more private").all()
    pooled = t[t["r"] == "all"]
    assert (pooled["n_pairs"] == 12).all() and (pooled["a_wins"] == 12).all()
    flipped = beyond.paired_privacy(runs, a="meir", b="mm")
    assert np.allclose(flipped["advantage_mean"], -0.3) and (flipped["verdict"] == "MEIR more private").all()
    md = beyond.paired_privacy_markdown(t)
    assert "| t | all | pearson_abs | 12 | 0.3 [0.3, 0.3] | 12/12 | MM more private |" in md
    few = beyond.paired_privacy(_pair_runs([0.1, 0.2, 0.3], [0.4, 0.5, 0.6], fracs=(0.5,)))
    assert (few["verdict"] == f"too few pairs (3 < {beyond.MIN_PAIRS})").all()


def test_paired_privacy_is_undecided_when_the_sign_flips_and_pairs_only_matching_seeds():
    runs = _pair_runs([0.1, 0.6, 0.2, 0.5, 0.1, 0.6], [0.4, 0.3, 0.5, 0.2, 0.4, 0.3], fracs=(0.5,))
    runs.append({"task": "t", "planner": "mm", "fraction": 0.5, "seed": 9, "pearson_abs": 0.0, "epic": 1.0,
                 "rollout": 0.0})  # no MEIR partner: not paired
    t = beyond.paired_privacy(runs)
    row = t[(t["r"] == "0.5") & (t["metric"] == "pearson_abs")].iloc[0]
    assert row["n_pairs"] == 6 and row["a_wins"] == 3 and row["verdict"] == "undecided"
    assert row["advantage_low"] < 0 < row["advantage_high"]
