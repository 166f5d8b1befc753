"""Speed of the exact tabular core: finite-horizon soft VI + occupancy, single-threaded.

Cases (median of repeats, wall-clock seconds):
- ``grid169x4_H500``: a 13 x 13 grid (the Four Rooms 13x13 size), 4 moves, slip 0.3 to the other
  moves, gamma 0.99, H = 500 (rows have at most 4 non-zeros, stored dense as the solvers take them);
- ``dense40x15_H100``: a dense random 40 x 15 MDP, gamma 0.9, H = 100;
- ``*_batch64``: the same with a stack of 64 rewards in one call.
Target: one H = 500 soft VI + occupancy on 169 x 4 under 50 ms on one core.

Writes ``benchmarks/results/core.json``. Run: ``.venv/bin/python benchmarks/bench_core.py [--repeats N]``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS",
             "VECLIB_MAXIMUM_THREADS", "BLIS_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import datetime  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402

from _results import write_json  # noqa: E402  (benchmarks/_results.py)
from reward_privacy import solvers  # noqa: E402
from reward_privacy.mdp import TabularMDP  # noqa: E402
from reward_privacy.run_provenance import cpu_model  # noqa: E402

TARGET_S = 0.050
OUT = Path(__file__).resolve().parent / "results" / "core.json"


def grid_mdp(side: int = 13, slip: float = 0.3, horizon: int = 500, gamma: float = 0.99, seed: int = 0) -> TabularMDP:
    """A side x side grid, actions up/right/down/left; the intended move with prob 1 - slip, each other
    move with slip / 3; moves into the border stay put. Reward U[-1, 1) per state, start in state 0."""
    S = side * side
    rows, cols = np.divmod(np.arange(S), side)
    moves = np.array([[-1, 0], [0, 1], [1, 0], [0, -1]])
    nr = np.clip(rows[:, None] + moves[None, :, 0], 0, side - 1)  # (S, 4) target of move m
    nc = np.clip(cols[:, None] + moves[None, :, 1], 0, side - 1)
    target = nr * side + nc  # (S, M)
    probs = np.full((4, 4), slip / 3)
    np.fill_diagonal(probs, 1 - slip)  # probs[a, m]
    P = np.zeros((S, 4, S))
    s_idx = np.repeat(np.arange(S)[:, None, None], 4, 1).repeat(4, 2)  # (S, A, M)
    a_idx = np.broadcast_to(np.arange(4)[None, :, None], (S, 4, 4))
    np.add.at(P, (s_idx, a_idx, np.broadcast_to(target[:, None, :], (S, 4, 4))), np.broadcast_to(probs, (S, 4, 4)))
    rng = np.random.default_rng(seed)
    start = np.zeros(S)
    start[0] = 1.0
    return TabularMDP(P, rng.uniform(-1, 1, S), gamma, horizon, start, name=f"grid{side}", grid_shape=(side, side))


def dense_mdp(S: int = 40, A: int = 15, horizon: int = 100, gamma: float = 0.9, seed: int = 0) -> TabularMDP:
    rng = np.random.default_rng(seed)
    P = rng.random((S, A, S))
    P /= P.sum(-1, keepdims=True)
    return TabularMDP(P, rng.uniform(-1, 1, S), gamma, horizon, np.full(S, 1.0 / S), name="dense")


def timeit(fn, repeats: int) -> dict[str, float]:
    fn()  # warm-up
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return {"median_s": statistics.median(ts), "min_s": min(ts), "max_s": max(ts), "repeats": repeats}


def bench_case(mdp: TabularMDP, reward: np.ndarray, repeats: int, beta: float = 250.0) -> dict[str, object]:
    pi = solvers.soft_vi(mdp, reward, inverse_temperature=beta).policy

    def vi() -> None:
        solvers.soft_vi(mdp, reward, inverse_temperature=beta)

    def occ() -> None:
        solvers.occupancy(mdp, pi, stationary=False)

    def both() -> None:
        p = solvers.soft_vi(mdp, reward, inverse_temperature=beta).policy
        solvers.occupancy(mdp, p, stationary=False)

    return {
        "S": mdp.n_states, "A": mdp.n_actions, "H": mdp.horizon, "gamma": mdp.gamma,
        "batch": int(np.prod(reward.shape[:-1])) if reward.ndim > 1 else 1,
        "inverse_temperature": beta,
        "soft_vi": timeit(vi, repeats),
        "occupancy": timeit(occ, repeats),
        "soft_vi_plus_occupancy": timeit(both, repeats),
    }


def machine_info() -> dict[str, object]:
    cpu = cpu_model()
    blas = "unknown"
    try:
        blas = np.__config__.CONFIG["Build Dependencies"]["blas"]["name"]
    except (AttributeError, KeyError, TypeError):
        pass
    return {
        "cpu": cpu, "logical_cpus": os.cpu_count(),
        "load_average_1m": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        "python": sys.version.split()[0], "numpy": np.__version__, "scipy": scipy.__version__,
        "blas": blas, "platform": platform.platform(),
        "threads": {k: os.environ[k] for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")},
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15, help="timed repeats of each single-reward case")
    ap.add_argument("--batch-repeats", type=int, default=5, help="timed repeats of each batch case")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    grid, dense = grid_mdp(), dense_mdp()
    cases = {
        "grid169x4_H500": bench_case(grid, grid.reward, args.repeats),
        "dense40x15_H100": bench_case(dense, dense.reward, args.repeats),
        "grid169x4_H500_batch64": bench_case(grid, rng.uniform(-1, 1, (64, grid.n_states)), args.batch_repeats),
        "dense40x15_H100_batch64": bench_case(dense, rng.uniform(-1, 1, (64, dense.n_states)), args.batch_repeats),
    }
    t = cases["grid169x4_H500"]["soft_vi_plus_occupancy"]["median_s"]
    result = {
        "benchmark": "bench_core",
        "date_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "machine": machine_info(),
        "target": {"case": "grid169x4_H500", "metric": "soft_vi_plus_occupancy.median_s",
                   "limit_s": TARGET_S, "measured_s": t, "met": bool(t < TARGET_S)},
        "cases": cases,
    }
    write_json(args.out, result, __file__)
    for name, c in cases.items():
        print(f"{name:26s} soft_vi {c['soft_vi']['median_s'] * 1e3:8.2f} ms  occupancy "
              f"{c['occupancy']['median_s'] * 1e3:8.2f} ms  both {c['soft_vi_plus_occupancy']['median_s'] * 1e3:8.2f} ms")
    print(f"target (<{TARGET_S * 1e3:.0f} ms, grid169x4_H500 both): {t * 1e3:.2f} ms -> "
          f"{'met' if t < TARGET_S else 'MISSED'}; wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
