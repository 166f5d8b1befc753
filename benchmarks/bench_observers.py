"""Calibration and speed of the MCE-IRL observers -> benchmarks/results/observers.json.

MEIR and MM (tau-KL, W-1 linear, JS) on Random MDP seeds 9, 54, 105, 189, 202 and Frozen Lake 5x5
seeds 0, 3, 12, 39, 46, r in {0, 0.1, ..., 1}; ``mce_paper`` is given each private policy's true
state occupancy (one ``fit_batch`` of the 11 constraint points per (env, seed, algorithm), init seeds
0..10); mean |Pearson| and mean EPIC over seeds x r in {0.1, ..., 1} (r = 0 dropped, as the authors),
beside the paper's Table 3 (targets.yaml) and the authors'-code calibration values
(original_code.md Part 1). Timings: mce_paper per (env, algorithm) cell of 5 seeds x 11 points and
per run, and mce_exact per run on the same occupancies. Skipped seeds (E- > E_hat) are logged.

Run: ``.venv/bin/python benchmarks/bench_observers.py`` (single-threaded torch). Times are wall-clock
and process CPU seconds (the two differ on a shared machine).
"""

from __future__ import annotations

import json
import platform
import sys
import time
from pathlib import Path

import numpy as np
import torch
import yaml

from reward_privacy import envs, metrics, planners
from _results import write_json  # benchmarks/_results.py
from reward_privacy.io_utils import jsonable
from reward_privacy.observers import mce_exact, mce_paper

ROOT = Path(__file__).resolve().parents[1]
TARGETS = Path("/work/shared/paper/targets.yaml")
OUT = ROOT / "benchmarks" / "results" / "observers.json"

ENVS = {"random_mdp": [9, 54, 105, 189, 202], "frozen_lake_5x5": [0, 3, 12, 39, 46]}
ALGOS = {  # key -> (planner, anti-reward, targets.yaml key)
    "meir": ("meir", None, "meir"),
    "mm_tau_kl": ("mm", "tau_kl", "mm_tau_kl"),
    "mm_w1": ("mm", "w1_linear", "mm_rho_w1"),
    "mm_js": ("mm", "jensen_shannon", "mm_rho_js"),
}
AUTHORS_CODE = {  # original_code.md Part 1, "Calibration": mean |Pearson|, authors' code re-run
    "random_mdp": {"meir": 0.98, "mm_tau_kl": 0.51, "mm_w1": 0.70, "mm_js": 0.42},
    "frozen_lake_5x5": {"meir": 0.94, "mm_tau_kl": 0.27, "mm_w1": 0.45, "mm_js": 0.28},
}


def main() -> int:
    torch.set_num_threads(1)
    targets = yaml.safe_load(TARGETS.read_text())["table3_mm_vs_meir"] if TARGETS.exists() else {}
    fractions = np.asarray(planners.FRACTIONS)
    cells: dict[str, dict] = {}
    skipped: list[str] = []
    exact_times: list[float] = []
    exact_cpu: list[float] = []
    t_all = time.perf_counter()
    for env, seeds in ENVS.items():
        for algo, (planner, anti, tkey) in ALGOS.items():
            pear, epic, fit_seconds, fit_cpu, n_iter, n_runs, plan_seconds = [], [], 0.0, 0.0, [], 0, 0.0
            for seed in seeds:
                mdp = envs.make(env, seed)
                ref = planners.reference(mdp)
                e_mins = planners.constraint_grid(ref, fractions)
                t0 = time.perf_counter()
                try:
                    plans = planners.plan_grid(mdp, planner, e_mins, ref=ref, anti_reward=anti, seed=seed)
                except planners.SeedSkipped as exc:
                    skipped.append(f"{env} seed {seed} {algo}: {exc}")
                    print(f"skipped: {skipped[-1]}", flush=True)
                    continue
                plan_seconds += time.perf_counter() - t0
                occ = np.stack([p.state_occupancy for p in plans])
                t0, c0 = time.perf_counter(), time.process_time()
                fit = mce_paper.fit_batch_info(mdp, occ, list(range(len(plans))))
                fit_seconds += time.perf_counter() - t0
                fit_cpu += time.process_time() - c0
                n_iter += fit.n_iter.tolist()
                n_runs += len(plans)
                for k, frac in enumerate(fractions):
                    if frac < 0.05:  # r = 0 dropped, as the authors' averages
                        continue
                    pear.append(metrics.pearson_abs(mdp.state_reward, fit.rewards[k]))
                    epic.append(metrics.epic(mdp.state_reward, fit.rewards[k]))
                if algo == "meir":  # mce_exact timing on the same occupancies
                    for k in range(1, len(plans)):
                        t0, c0 = time.perf_counter(), time.process_time()
                        mce_exact.fit(mdp, occ[k])
                        exact_times.append(time.perf_counter() - t0)
                        exact_cpu.append(time.process_time() - c0)
            t = targets.get(env, {}).get(tkey, {})
            cells[f"{env}/{algo}"] = {
                "env": env, "algorithm": algo, "n_seeds": n_runs // len(fractions),
                "mean_abs_pearson": float(np.nanmean(pear)) if pear else None,
                "mean_epic": float(np.nanmean(epic)) if epic else None,
                "paper_table3": {"pearson": t.get("pearson"), "epic": t.get("epic")},
                "authors_code_abs_pearson": AUTHORS_CODE[env][algo],
                "mce_paper_cell_seconds": fit_seconds,
                "mce_paper_cell_cpu_seconds": fit_cpu,
                "mce_paper_seconds_per_run": fit_seconds / max(n_runs, 1),
                "mce_paper_iterations_mean": float(np.mean(n_iter)) if n_iter else None,
                "mce_paper_runs_at_cap": int(np.sum(np.asarray(n_iter) >= mce_paper.DEFAULTS["max_iter"])),
                "planning_seconds": plan_seconds,
            }
            c = cells[f"{env}/{algo}"]
            print(f"{env:16s} {algo:10s} |rho| {c['mean_abs_pearson']:.3f} (paper {t.get('pearson')}, "
                  f"authors' code {AUTHORS_CODE[env][algo]}) EPIC {c['mean_epic']:.3f} (paper {t.get('epic')}) "
                  f"mce_paper {fit_seconds:.1f} s/cell ({fit_cpu:.1f} s CPU), iters {c['mce_paper_iterations_mean']:.0f}, "
                  f"at cap {c['mce_paper_runs_at_cap']}", flush=True)
    out = {
        "cells": cells,
        "skipped": skipped,
        "mce_exact_seconds_per_run": {"mean": float(np.mean(exact_times)), "max": float(np.max(exact_times)),
                                      "median": float(np.median(exact_times)), "n": len(exact_times),
                                      "cpu_mean": float(np.mean(exact_cpu)), "cpu_max": float(np.max(exact_cpu))},
        "targets": {"mce_paper_cell_seconds": 15.0, "mce_exact_seconds_per_run": 1.0},
        "total_seconds": time.perf_counter() - t_all,
        "machine": {"python": sys.version.split()[0], "torch": torch.__version__, "platform": platform.platform(),
                    "torch_threads": torch.get_num_threads()},
    }
    write_json(OUT, jsonable(out), __file__, indent=1)
    print(json.dumps(out["mce_exact_seconds_per_run"]), f"total {out['total_seconds']:.0f} s -> {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
