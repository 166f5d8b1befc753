"""Side by side with the authors' code: one Table 3 cell = 5 seeds x 11 constraint points, end to end.

Per (environment, algorithm) cell, in one process and one thread: build each seed's MDP and reference
quantities, the anti-reward (with the authors' skip rule), the private policies at the 11 points
(``planners.plan_grid``), and MCE-IRL (``mce_paper``, the authors' observer model) on each policy's
true occupancy. The authors' code took, on this kind of machine and one core per cell (issue 8):
Random MDP MEIR 283 s, tau-KL 469 s, W-1 720 s, JS 488 s; Frozen Lake 5x5 MEIR 186 s, tau-KL 621 s,
W-1 298 s, JS 345 s. Goal: at least 20 times faster in every cell.

Run: ``.venv/bin/python benchmarks/bench_vs_reference.py`` -> ``benchmarks/results/vs_reference.json``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import json  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

from reward_privacy import anti_rewards, envs, planners  # noqa: E402
from reward_privacy.observers import mce_paper  # noqa: E402

SEEDS = {"random_mdp": [9, 54, 105, 189, 202], "frozen_lake_5x5": [0, 3, 12, 39, 46]}
ALGOS = {"meir": None, "tau_kl": "tau_kl", "w1": "w1_linear", "js": "jensen_shannon"}
REFERENCE_S = {("random_mdp", "meir"): 283, ("random_mdp", "tau_kl"): 469, ("random_mdp", "w1"): 720,
               ("random_mdp", "js"): 488, ("frozen_lake_5x5", "meir"): 186, ("frozen_lake_5x5", "tau_kl"): 621,
               ("frozen_lake_5x5", "w1"): 298, ("frozen_lake_5x5", "js"): 345}
OUT = Path(__file__).resolve().parent / "results" / "vs_reference.json"


def cell(env: str, algo: str) -> dict:
    """Time one cell; also return the mean |Pearson| so the work is visibly the real one."""
    t0 = time.perf_counter()
    pearson, skipped = [], []
    for seed in SEEDS[env]:
        mdp = envs.make(env, seed)
        ref = planners.reference(mdp)
        grid = planners.constraint_grid(ref)
        name = ALGOS[algo]
        if name is None:
            res = planners.plan_grid(mdp, "meir", grid, ref=ref)
        else:
            anti = anti_rewards.make(name, mdp, ref, rng=np.random.default_rng(seed))
            try:
                planners.check_anti_reward(ref, anti, seed=seed)
            except planners.SeedSkipped:
                skipped.append(seed)
                continue
            res = planners.plan_grid(mdp, "mm", grid, ref=ref, anti_reward=anti, enforce_constraint=False)
        occ = np.stack([r.state_occupancy for r in res])
        rec = mce_paper.fit_batch(mdp, occ, seeds=[seed] * len(res))
        R = mdp.state_reward
        pearson += [abs(np.corrcoef(R, x)[0, 1]) for x in rec[1:]]  # r = 0 dropped, as the tables
    wall = time.perf_counter() - t0
    ref_s = REFERENCE_S[(env, algo)]
    return {"env": env, "algorithm": algo, "wall_s": wall, "reference_s": ref_s, "speedup": ref_s / wall,
            "skipped_seeds": skipped, "mean_abs_pearson": float(np.mean(pearson)) if pearson else None}


def main() -> None:
    torch.set_num_threads(1)
    rows = [cell(env, algo) for env in SEEDS for algo in ALGOS]
    for r in rows:
        print(f"{r['env']:16s} {r['algorithm']:7s} {r['wall_s']:7.1f} s  (authors {r['reference_s']} s, "
              f"x{r['speedup']:.0f})  |pearson| {r['mean_abs_pearson']}")
    out = {"cells": rows, "min_speedup": min(r["speedup"] for r in rows),
           "total_wall_s": sum(r["wall_s"] for r in rows),
           "machine": {"python": platform.python_version(), "cpu_count": os.cpu_count(), "threads": 1,
                       "torch": torch.__version__, "load_avg_at_end": os.getloadavg()},
           "command": ".venv/bin/python benchmarks/bench_vs_reference.py"}
    OUT.parent.mkdir(parents=True, exist_ok=True)
    tmp = OUT.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(out, indent=2, sort_keys=True) + "\n")
    tmp.replace(OUT)
    print(f"min speedup x{out['min_speedup']:.1f} -> {OUT}")


if __name__ == "__main__":
    main()
