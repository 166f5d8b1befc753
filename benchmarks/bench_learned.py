"""Speed of the learned components: IQ-Learn (observer) and DQFN (baseline), single-threaded.

Measured (wall-clock seconds, one core, at the paper's settings):
- ``iq_learn_single/<env>``: one IQ-Learn run (4688 updates, batch 64, 10 demonstrations);
- ``iq_learn_batch22/<env>``: the 22 runs of one (env, seed) of Figure 4 (11 constraints x 2
  planners) trained together by ``iq_learn.fit_batch``;
- ``dqfn/<env>``: one full DQFN run (2e5 steps, sigma 1.0) with SB3 (``dqfn.train``);
- ``dqfn_batch20/<env>``: the 20 full runs (5 seeds x sigmas {0.25, 0.5, 0.75, 1}) of one env of
  Table 1 trained together by ``dqfn_batched.train_batch`` (frozen lake 5x5, four rooms 9x9, and the
  workbench's 4-action random MDP ``random_mdp_a4``).
Projected totals (serial, one core; halve for 2 cores running 2 jobs):
- Figure 4: 3 envs (cyber, frozen lake 5x5, random) x 5 seeds x 22 runs, batched per (env, seed);
- Figure 2: Four Rooms 9x9, 5 seeds x the 6-point sigma grid {0.25, 0.5, 0.75, 1, 1.5, 2};
- Table 1: 3 envs (frozen lake 5x5, four rooms 9x9, random) x 5 seeds x 4 sigmas; with SB3 the random
  MDP runs are costed as frozen lake's (both small; the step cost does not depend on S).
- batched: Table 1 = the three measured batches of 20; Figure 2 = one Four Rooms batch of 30, costed
  as 30/20 of the measured batch of 20 (the update cost grows about linearly in B); the workbench's
  7-point grid (with sigma 0) shares its 4 Table 1 sigmas with Table 1, so it adds 15 runs only.

Writes ``benchmarks/results/learned.json``. Run: ``.venv/bin/python benchmarks/bench_learned.py
[--part all|iq|dqfn|batched]``; a single part updates its keys in the existing file.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import datetime  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

from reward_privacy import envs, solvers  # noqa: E402
from reward_privacy.baselines import dqfn, dqfn_batched  # noqa: E402
from _results import write_json  # noqa: E402  (benchmarks/_results.py)
from reward_privacy.io_utils import jsonable  # noqa: E402
from reward_privacy.observers import iq_learn  # noqa: E402
from reward_privacy.rollout import sample_trajectories  # noqa: E402

OUT = Path(__file__).resolve().parent / "results" / "learned.json"
IQ_ENVS = {"frozen_lake_5x5": ("frozen_lake", {"size": 5}), "four_rooms_9x9": ("four_rooms", {"room_size": 4}),
           "cyber_mtd": ("cyber_mtd", {}), "random_mdp": ("random_mdp", {})}
DQ_ENVS = {"frozen_lake_5x5": IQ_ENVS["frozen_lake_5x5"], "four_rooms_9x9": IQ_ENVS["four_rooms_9x9"]}
BATCH_ENVS = {**DQ_ENVS, "random_mdp_a4": ("random_mdp", {"n_actions": 4})}
TABLE1_SIGMAS, SEEDS = (0.25, 0.5, 0.75, 1.0), (0, 1, 2, 3, 4)


def _demos(mdp, n_sets: int) -> list:
    """10 demonstrations of a MEIR-like policy (soft VI at lambda 5) per run."""
    pi = solvers.soft_vi(mdp, inverse_temperature=5.0).policy
    return [sample_trajectories(mdp, pi, 10, np.random.default_rng(i)) for i in range(n_sets)]


def bench_iq(res: dict) -> None:
    T = res["timings_s"]
    for key, (name, kw) in IQ_ENVS.items():
        mdp = envs.make(name, 0, **kw)
        trs = _demos(mdp, 22)
        t = time.perf_counter()
        iq_learn.fit(mdp, trs[0], seed=0)
        T[f"iq_learn_single/{key}"] = time.perf_counter() - t
        t = time.perf_counter()
        iq_learn.fit_batch(mdp, trs, list(range(22)))
        T[f"iq_learn_batch22/{key}"] = time.perf_counter() - t
        print(key, T[f"iq_learn_single/{key}"], T[f"iq_learn_batch22/{key}"], flush=True)


def bench_dqfn(res: dict) -> None:
    T = res["timings_s"]
    for key, (name, kw) in DQ_ENVS.items():
        mdp = envs.make(name, 0, **kw)
        t = time.perf_counter()
        r = dqfn.train(mdp, sigma=1.0, seed=0)
        T[f"dqfn/{key}"] = time.perf_counter() - t
        res["diagnostics"][f"dqfn/{key}"] = {k: r.diagnostics[k] for k in ("n_updates", "normalised_return")}
        print(key, T[f"dqfn/{key}"], r.diagnostics["normalised_return"], flush=True)


def bench_batched(res: dict) -> None:
    T = res["timings_s"]
    pairs = [(sg, sd) for sg in TABLE1_SIGMAS for sd in SEEDS]
    for key, (name, kw) in BATCH_ENVS.items():
        mdp = envs.make(name, 0, **kw)
        t = time.perf_counter()
        out = dqfn_batched.train_batch(mdp, sigmas=[p[0] for p in pairs], seeds=[p[1] for p in pairs])
        T[f"dqfn_batch20/{key}"] = time.perf_counter() - t
        norm = np.array([r.diagnostics["normalised_return"] for r in out]).reshape(len(TABLE1_SIGMAS), len(SEEDS))
        res["diagnostics"][f"dqfn_batch20/{key}"] = {
            "n_updates": out[0].diagnostics["n_updates"], "sigmas": list(TABLE1_SIGMAS), "seeds": list(SEEDS),
            "normalised_return_mean_by_sigma": [float(x) for x in norm.mean(axis=1)],
            "normalised_return_min_by_sigma": [float(x) for x in norm.min(axis=1)],
            "normalised_return_max_by_sigma": [float(x) for x in norm.max(axis=1)],
        }
        print(key, T[f"dqfn_batch20/{key}"], norm.mean(axis=1), flush=True)


def projections(res: dict) -> None:
    T = res["timings_s"]
    proj: dict = {}
    if all(f"iq_learn_batch22/{k}" in T for k in ("cyber_mtd", "frozen_lake_5x5", "random_mdp")):
        proj["figure4_iq_330_runs"] = 5 * sum(T[f"iq_learn_batch22/{k}"] for k in ("cyber_mtd", "frozen_lake_5x5", "random_mdp"))
    if all(f"dqfn/{k}" in T for k in DQ_ENVS):
        proj["figure2_dqfn_30_runs"] = 5 * 6 * T["dqfn/four_rooms_9x9"]
        proj["table1_dqfn_60_runs"] = 5 * 4 * (2 * T["dqfn/frozen_lake_5x5"] + T["dqfn/four_rooms_9x9"])
    if all(f"dqfn_batch20/{k}" in T for k in BATCH_ENVS):
        tab1 = sum(T[f"dqfn_batch20/{k}"] for k in BATCH_ENVS)
        proj["table1_dqfn_batched_60_runs"] = tab1
        proj["figure2_dqfn_batched_30_runs"] = 30 / 20 * T["dqfn_batch20/four_rooms_9x9"]
        proj["workbench_dqfn_batched_table1_plus_fig2_extra_15_runs"] = tab1 + 15 / 20 * T["dqfn_batch20/four_rooms_9x9"]
    res["projected_serial_s"] = proj
    res["projected_2cores_s"] = {k: v / 2 for k, v in proj.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=("all", "iq", "dqfn", "batched"), default="all")
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    res: dict = {"timings_s": {}, "diagnostics": {}}
    if args.part != "all" and OUT.exists():
        res = json.loads(OUT.read_text())
        for k in ("host", "host_speed"):  # recorded anew for this run
            res.pop(k, None)
    if args.part in ("all", "iq"):
        bench_iq(res)
    if args.part in ("all", "dqfn"):
        bench_dqfn(res)
    if args.part in ("all", "batched"):
        bench_batched(res)
    projections(res)
    res["machine"] = {"python": platform.python_version(), "torch": torch.__version__,
                      "cpu_count": os.cpu_count(), "threads": 1,
                      "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")}
    res["note"] = ("One process at a time on a 2-core machine; its speed varies (host_speed, at the end). "
                   "IQ-Learn: 4688 updates (the authors' count), batch 64, alpha 0.05, lr 1e-4, 64-64 MLP on rbf50. "
                   "DQFN: SB3 DQN, 2e5 steps, learning_starts 5e4, sigma 1.0. "
                   "dqfn_batch20: dqfn_batched.train_batch, the same algorithm and settings, 20 runs "
                   "(5 seeds x sigmas 0.25-1) in lockstep on one core.")
    if args.part != "all":  # the other parts' keys come from the earlier run that wrote them
        res["note"] += f" Last run: --part {args.part} only; the other parts' keys are kept from the file."
    write_json(OUT, jsonable(res), __file__, indent=1)
    print(res["projected_serial_s"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
