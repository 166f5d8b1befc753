"""Side by side with the authors' code: one Table 3 cell = seeds x 11 constraint points, end to end.

Per (environment, algorithm) cell, in one process and one thread: build each seed's MDP and reference
quantities, the anti-reward (with the authors' tau-KL skip check, ``rho_star``, which keeps every seed
as their code does), the private policies at the 11 points (``planners.plan_grid``, the authors' output
``enforce_constraint=False``, no exact-optimum diagnostics: the same work as theirs), and MCE-IRL
(``mce_paper``, 1000 epochs cap) on each policy's true occupancy.

Ours is the process CPU time of ``cell()`` after a warm-up call on the cell's first seed (imports and
numba compilation excluded), the fastest of ``--repeats`` calls (default 3, taken round the cells;
every call's time is recorded), as the reference is the fastest of the authors' runs: on a shared
machine the same code's CPU time varies by up to 50% between runs and 2x between days, so the file
records ``host_speed`` at the start and at the end (``benchmarks/_results.py``). The reference is the
authors' published code, run on this project's machine alternately with ours, one process at a time
and one thread each, in CPU seconds (fastest of their runs; that day's host speed was not recorded):
Random MDP MEIR 37.9, Random MDP tau-KL 60.1, Frozen Lake 5x5 W-1 linear 80.5, Four Rooms 9x9 MEIR on
seeds 11 and 15 only 633.1. Cells without a measured reference are timed and reported without a ratio.
Goal: a CPU ratio of at least 20 in every measured cell. This ratio moves with the host's speed of the
day; ``bench_vs_anchor.py`` measures it through the commit the reference was timed beside, which cancels it.

Run: ``.venv/bin/python benchmarks/bench_vs_reference.py [--repeats N]`` -> ``benchmarks/results/vs_reference.json``.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import platform  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

import _anchor_worker  # noqa: E402  (benchmarks/_anchor_worker.py: the cell)
from _results import host_speed, write_json  # noqa: E402  (benchmarks/_results.py)

SEEDS = {"random_mdp": [9, 54, 105, 189, 202], "frozen_lake_5x5": [0, 3, 12, 39, 46],
         "four_rooms_9x9": [11, 15, 18, 76, 79]}
# (env, algorithm, seeds) -> the authors' CPU seconds (fastest of their runs, measured side by side)
REFERENCE_CPU_S = {("random_mdp", "meir", None): 37.9, ("random_mdp", "tau_kl", None): 60.1,
                   ("frozen_lake_5x5", "w1", None): 80.5, ("four_rooms_9x9", "meir", (11, 15)): 633.1}
CELLS = [("random_mdp", "meir", None), ("random_mdp", "tau_kl", None), ("frozen_lake_5x5", "w1", None),
         ("four_rooms_9x9", "meir", (11, 15)), ("random_mdp", "w1", None), ("random_mdp", "js", None),
         ("frozen_lake_5x5", "meir", None), ("frozen_lake_5x5", "tau_kl", None), ("frozen_lake_5x5", "js", None)]
OUT = Path(__file__).resolve().parent / "results" / "vs_reference.json"


def cell(env: str, algo: str, seeds=None) -> dict:
    """Run one cell (``seeds`` default: the paper's five); also return the mean |Pearson| (r >= 0.1) so
    the work is visibly the real one (``_anchor_worker.cell``, which times older commits the same way)."""
    return _anchor_worker.cell(env, algo, list(SEEDS[env] if seeds is None else seeds))


def timed(cells, repeats: int = 3) -> list[dict]:
    """CPU seconds of each cell ``(env, algo, seeds)`` after a warm-up on its first seed: the fastest of
    ``repeats`` calls (all recorded), with the reference ratio if measured. The calls go round the cells
    (all cells once, then again), so a slow spell of the host falls on one call of each cell, not on all
    calls of one."""
    for env, algo, seeds in cells:
        cell(env, algo, (SEEDS[env] if seeds is None else list(seeds))[:1])  # warm-up: numba caches, torch
    cpus = [[] for _ in cells]
    walls = [[] for _ in cells]
    outs = [None] * len(cells)
    for _ in range(repeats):
        for i, (env, algo, seeds) in enumerate(cells):
            c0, w0 = time.process_time(), time.perf_counter()
            outs[i] = cell(env, algo, None if seeds is None else list(seeds))
            cpus[i].append(time.process_time() - c0)
            walls[i].append(time.perf_counter() - w0)
    rows = []
    for (env, algo, seeds), c, w, out in zip(cells, cpus, walls, outs):
        cpu = min(c)
        ref = REFERENCE_CPU_S.get((env, algo, seeds))
        rows.append({"env": env, "algorithm": algo, "seeds": list(SEEDS[env] if seeds is None else seeds),
                     "cpu_s": cpu, "cpu_s_runs": c, "wall_s": w[c.index(cpu)], "reference_cpu_s": ref,
                     "cpu_ratio": None if ref is None else ref / cpu, **out})
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="timed calls per cell; the fastest is reported")
    args = ap.parse_args()
    if args.repeats < 1:
        ap.error(f"--repeats: {args.repeats}; must be >= 1")
    torch.set_num_threads(1)
    speed_at_start = host_speed()  # write_json records it again at the end
    rows = timed(CELLS, args.repeats)
    for r in rows:
        ratio = "" if r["cpu_ratio"] is None else f"(authors {r['reference_cpu_s']} CPU-s, x{r['cpu_ratio']:.1f})"
        print(f"{r['env']:16s} {r['algorithm']:7s} {r['cpu_s']:7.2f} CPU-s {ratio}  |pearson| {r['mean_abs_pearson']}")
    measured = [r["cpu_ratio"] for r in rows if r["cpu_ratio"] is not None]
    out = {"cells": rows, "min_cpu_ratio": min(measured),
           "total_cpu_s": sum(r["cpu_s"] for r in rows),
           "repeats": args.repeats, "host_speed_at_start": speed_at_start,
           "machine": {"python": platform.python_version(), "cpu_count": os.cpu_count(), "threads": 1,
                       "torch": torch.__version__, "load_avg_at_end": os.getloadavg()}}
    write_json(OUT, out, __file__)
    print(f"min CPU ratio x{out['min_cpu_ratio']:.1f} -> {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
