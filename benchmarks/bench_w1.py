"""W-1 anti-rewards: ``anti_rewards.make("w1_linear" / "w1_nn", ...)`` with the torch autograd + Adam
trainer (``_w1_once_torch``) against the hand-written default (``_w1_once``), back to back in one
process, min of N runs each, with the numbers compared (max |r-_torch - r-_new| and |E-| differences).

Torch threads: the pipeline's jobs run with OMP_NUM_THREADS=1, and this script sets it unless the
environment already does (``OMP_NUM_THREADS=2 ... bench_w1.py`` times the torch path with two threads;
the hand-written path always uses one).

Run: ``.venv/bin/python benchmarks/bench_w1.py [N]`` -> ``benchmarks/results/w1.json``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

from _results import write_json  # noqa: E402  (benchmarks/_results.py)
from reward_privacy import anti_rewards, envs, planners  # noqa: E402

CASES = [("frozen_lake_5x5", 0), ("four_rooms_9x9", 11)]
OUT = Path(__file__).resolve().parent / "results" / "w1.json"


def _timed_make(trainer, name: str, mdp, ref) -> tuple[float, anti_rewards.AntiReward, float]:
    """(seconds, anti-reward, seconds in _rho_opt) of one ``make(name, ..., rng=0)`` with ``trainer``."""
    fast, rho_opt = anti_rewards._w1_once, anti_rewards._rho_opt
    spent = [0.0]

    def timed_rho_opt(*args):
        t = time.perf_counter()
        out = rho_opt(*args)
        spent[0] += time.perf_counter() - t
        return out

    anti_rewards._w1_once, anti_rewards._rho_opt = trainer, timed_rho_opt
    try:
        t = time.perf_counter()
        a = anti_rewards.make(name, mdp, ref, rng=0)
        return time.perf_counter() - t, a, spent[0]
    finally:
        anti_rewards._w1_once, anti_rewards._rho_opt = fast, rho_opt


def main(n_runs: int = 3) -> list[dict]:
    rows = []
    for env, seed in CASES:
        mdp = envs.make(env, seed)
        ref = planners.reference(mdp)
        for name in ("w1_linear", "w1_nn"):
            best: dict[str, tuple] = {}
            for _ in range(n_runs):
                for label, trainer in (("torch", anti_rewards._w1_once_torch), ("new", anti_rewards._w1_once)):
                    run = _timed_make(trainer, name, mdp, ref)
                    if label not in best or run[0] < best[label][0]:
                        best[label] = run
            (t_old, a, rho_old), (t_new, b, rho_new) = best["torch"], best["new"]
            row = {
                "env": env, "seed": seed, "name": name, "torch_threads_old": torch.get_num_threads(),
                "old_s": round(t_old, 3), "new_s": round(t_new, 3), "speedup": round(t_old / t_new, 2),
                "rho_opt_share_new": round(rho_new / t_new, 3), "retries": int(b.diagnostics["retries"]),
                "max_abs_diff_reward": float(np.max(np.abs(a.reward - b.reward))),
                "abs_diff_e_minus": abs(a.e_minus - b.e_minus),
                "abs_diff_e_minus_final": abs(a.diagnostics["e_minus_final"] - b.diagnostics["e_minus_final"]),
            }
            rows.append(row)
            print(json.dumps(row), flush=True)
    return rows


def run(argv: list[str]) -> int:
    """``bench_w1.py [N]``: :func:`main` with N runs, then write ``benchmarks/results/w1.json``."""
    if len(argv) > 1:
        print(f"usage: bench_w1.py [N]; got {argv!r}", file=sys.stderr)
        return 2
    n = int(argv[0]) if argv else 3
    rows = main(n)
    write_json(OUT, {"machine": platform.processor() or platform.machine(), "runs": n,
                     "omp_num_threads": os.environ.get("OMP_NUM_THREADS"), "rows": rows},
               __file__, argv=argv, indent=1, sort_keys=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(run(sys.argv[1:]))
