"""Speed of the learned components: IQ-Learn (observer) and DQFN (baseline), single-threaded.

Measured (wall-clock seconds, one core, at the paper's settings):
- ``iq_learn_single/<env>``: one IQ-Learn run (4688 updates, batch 64, 10 demonstrations);
- ``iq_learn_batch22/<env>``: the 22 runs of one (env, seed) of Figure 4 (11 constraints x 2
  planners) trained together by ``iq_learn.fit_batch``;
- ``dqfn/<env>``: one full DQFN run (2e5 steps, sigma 1.0).
Projected totals (serial, one core; halve for 2 cores running 2 jobs):
- Figure 4: 3 envs (cyber, frozen lake 5x5, random) x 5 seeds x 22 runs, batched per (env, seed);
- Figure 2: Four Rooms 9x9, 5 seeds x the 6-point sigma grid {0.25, 0.5, 0.75, 1, 1.5, 2};
- Table 1: 3 envs (frozen lake 5x5, four rooms 9x9, random) x 5 seeds x 4 sigmas; random MDP runs
  are costed as frozen lake's (both small; the step cost does not depend on S).

Writes ``benchmarks/results/learned.json``. Run: ``.venv/bin/python benchmarks/bench_learned.py``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import datetime  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

from reward_privacy import envs, solvers  # noqa: E402
from reward_privacy.baselines import dqfn  # noqa: E402
from reward_privacy.io_utils import write_json  # noqa: E402
from reward_privacy.observers import iq_learn  # noqa: E402
from reward_privacy.rollout import sample_trajectories  # noqa: E402

OUT = Path(__file__).resolve().parent / "results" / "learned.json"
IQ_ENVS = {"frozen_lake_5x5": ("frozen_lake", {"size": 5}), "four_rooms_9x9": ("four_rooms", {"room_size": 4}),
           "cyber_mtd": ("cyber_mtd", {}), "random_mdp": ("random_mdp", {})}
DQ_ENVS = {"frozen_lake_5x5": IQ_ENVS["frozen_lake_5x5"], "four_rooms_9x9": IQ_ENVS["four_rooms_9x9"]}


def _demos(mdp, n_sets: int) -> list:
    """10 demonstrations of a MEIR-like policy (soft VI at lambda 5) per run."""
    pi = solvers.soft_vi(mdp, inverse_temperature=5.0).policy
    return [sample_trajectories(mdp, pi, 10, np.random.default_rng(i)) for i in range(n_sets)]


def main() -> None:
    torch.set_num_threads(1)
    res: dict = {"timings_s": {}, "diagnostics": {}}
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
    for key, (name, kw) in DQ_ENVS.items():
        mdp = envs.make(name, 0, **kw)
        t = time.perf_counter()
        r = dqfn.train(mdp, sigma=1.0, seed=0)
        T[f"dqfn/{key}"] = time.perf_counter() - t
        res["diagnostics"][f"dqfn/{key}"] = {k: r.diagnostics[k] for k in ("n_updates", "normalised_return")}
        print(key, T[f"dqfn/{key}"], r.diagnostics["normalised_return"], flush=True)
    fig4 = 5 * sum(T[f"iq_learn_batch22/{k}"] for k in ("cyber_mtd", "frozen_lake_5x5", "random_mdp"))
    fig2 = 5 * 6 * T["dqfn/four_rooms_9x9"]
    tab1 = 5 * 4 * (2 * T["dqfn/frozen_lake_5x5"] + T["dqfn/four_rooms_9x9"])
    res["projected_serial_s"] = {"figure4_iq_330_runs": fig4, "figure2_dqfn_30_runs": fig2,
                                 "table1_dqfn_60_runs": tab1}
    res["projected_2cores_s"] = {k: v / 2 for k, v in res["projected_serial_s"].items()}
    res["machine"] = {"python": platform.python_version(), "torch": torch.__version__,
                      "cpu_count": os.cpu_count(), "threads": 1,
                      "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")}
    res["note"] = ("Shared 2-core machine with other jobs running: timings are upper bounds. "
                   "IQ-Learn: 4688 updates (the authors' count), batch 64, alpha 0.05, lr 1e-4, 64-64 MLP on rbf50. "
                   "DQFN: SB3 DQN, 2e5 steps, learning_starts 5e4, sigma 1.0.")
    write_json(OUT, res)
    print(res["projected_serial_s"])


if __name__ == "__main__":
    main()
