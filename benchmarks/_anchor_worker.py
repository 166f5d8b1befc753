"""One Table 3 cell per request, for ``bench_vs_anchor.py``: run with ``PYTHONPATH`` at either tree's
``src/`` (this checkout's or an older commit's), so the same harness times both.

Protocol: one JSON object per line on standard input, ``{"env", "algo", "seeds"}`` (with ``"floor":
true``: the cell's pinned calls alone, ``_floor.py``, on this tree only: ``{"cpu_s", "wall_s",
"run_iterations", "src"}``); one JSON object per
line on standard output, ``{"cpu_s", "wall_s", "cycles", "instructions", "mean_abs_pearson",
"skipped_seeds", "src"}``: the call's process CPU seconds, and the user-mode CPU cycles and
instructions the kernel's performance counters saw (``perf_event_open``; ``null`` where the counters
are not available). Cycles do not count the time the host takes the core away, nor change with its
clock, so they vary less between calls than CPU seconds do. An empty line ends the worker. One thread
(BLAS, OpenMP, torch).

The cell is ``bench_vs_reference.cell``'s work written against the calls both trees have
(``envs.make``, ``planners.reference``, ``constraint_grid``, ``plan_grid``, ``anti_rewards.make``,
``mce_paper.fit_batch``): keyword arguments a tree's ``plan_grid`` lacks (``exact_gap``, ``skip_check``)
are left out (``plan_grid`` runs the seed-skip check itself; the authors' ``rho_star`` check keeps every
seed of these cells). ``bench_vs_reference.cell`` is this function. Not a benchmark itself.
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import ctypes  # noqa: E402
import inspect  # noqa: E402
import json  # noqa: E402
import struct  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

import reward_privacy  # noqa: E402
from reward_privacy import anti_rewards, envs, planners  # noqa: E402
from reward_privacy.observers import mce_paper  # noqa: E402

ALGOS = {"meir": None, "tau_kl": "tau_kl", "w1": "w1_linear", "js": "jensen_shannon"}
_GRID_KW = inspect.signature(planners.plan_grid).parameters
MM_KW = {k: v for k, v in {"exact_gap": False, "skip_check": "rho_star"}.items() if k in _GRID_KW}
# A tree without skip_check rejected an E_min below the anti-reward's E- with a ValueError: a skipped seed
SKIPPED = (planners.SeedSkipped,) if "skip_check" in _GRID_KW else (planners.SeedSkipped, ValueError)


def _counter(config: int) -> int | None:
    """A user-mode hardware counter of this process (``config`` 0: CPU cycles, 1: instructions), counting
    from now; None where ``perf_event_open`` is refused (no PMU, ``perf_event_paranoid`` > 2)."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.syscall.restype = ctypes.c_long
    # struct perf_event_attr, the 64-byte first version: type (0: hardware), size, config, sample_period,
    # sample_type, read_format, flags (disabled | inherit | exclude_kernel | exclude_hv), wakeup_events,
    # bp_type, config1
    attr = ctypes.create_string_buffer(struct.pack("IIQQQQQIIQ", 0, 64, config, 0, 0, 0, 1 | 2 | 32 | 64, 0, 0, 0), 64)
    fd = libc.syscall(298, attr, 0, -1, -1, 0) if sys.platform == "linux" and os.uname().machine == "x86_64" else -1
    if fd < 0:
        return None
    libc.ioctl(fd, 0x2400, 0)  # PERF_EVENT_IOC_ENABLE
    return fd


def _read(fd: int | None) -> int | None:
    return None if fd is None else struct.unpack("q", os.read(fd, 8))[0]


def plans(env: str, algo: str, seed: int):
    """``(mdp, the 11 constraint points' plans)`` of one seed, or None where the seed is skipped."""
    mdp = envs.make(env, seed)
    ref = planners.reference(mdp)
    grid = planners.constraint_grid(ref)
    name = ALGOS[algo]
    if name is None:
        return mdp, planners.plan_grid(mdp, "meir", grid, ref=ref)
    anti = anti_rewards.make(name, mdp, ref, rng=np.random.default_rng(seed))
    try:
        return mdp, planners.plan_grid(mdp, "mm", grid, ref=ref, anti_reward=anti, enforce_constraint=False, **MM_KW)
    except SKIPPED:
        return None


def cell(env: str, algo: str, seeds: list[int]) -> dict:
    """Plan the 11 constraint points of each seed and fit MCE-IRL to each true occupancy."""
    pearson, skipped = [], []
    for seed in seeds:
        got = plans(env, algo, seed)
        if got is None:
            skipped.append(int(seed))
            continue
        mdp, res = got
        occ = np.stack([r.state_occupancy for r in res])
        rec = mce_paper.fit_batch(mdp, occ, seeds=[seed] * len(res))
        R = mdp.state_reward
        pearson += [abs(np.corrcoef(R, x)[0, 1]) for x in rec[1:]]  # r = 0 dropped, as the tables
    return {"skipped_seeds": skipped, "mean_abs_pearson": float(np.mean(pearson)) if pearson else None}


_FLOOR_SHAPES: dict = {}


def floor(env: str, algo: str, seeds: list[int]) -> tuple[dict, float, float]:
    """``(info, CPU-s, wall-s)`` of the cell's pinned calls replayed alone (``_floor.py``; this tree only).
    The first request of a cell runs its fits once to learn their shapes, untimed."""
    import _floor  # noqa: PLC0415  (benchmarks/_floor.py: the current tree's internals)

    key = (env, algo, tuple(seeds))
    if key not in _FLOOR_SHAPES:
        shapes = []
        for seed in seeds:
            got = plans(env, algo, seed)
            if got is not None:
                mdp, res = got
                shapes.append(_floor.fit_shape(mdp, np.stack([r.state_occupancy for r in res]), [seed] * len(res)))
        _FLOOR_SHAPES[key] = shapes
    shapes = _FLOOR_SHAPES[key]
    c0, w0 = time.process_time(), time.perf_counter()
    _floor.replay(shapes)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    return {"run_iterations": int(sum(s.n_iter.sum() for s in shapes))}, cpu, wall


def main() -> int:
    torch.set_num_threads(1)
    cycles, instructions = _counter(0), _counter(1)
    for line in sys.stdin:
        if not line.strip():
            break
        req = json.loads(line)
        if req.get("floor"):
            out, cpu, wall = floor(req["env"], req["algo"], [int(s) for s in req["seeds"]])
            out.update(cpu_s=cpu, wall_s=wall, src=os.path.dirname(reward_privacy.__file__))
            print(json.dumps(out), flush=True)
            continue
        y0, i0 = _read(cycles), _read(instructions)
        c0, w0 = time.process_time(), time.perf_counter()
        out = cell(req["env"], req["algo"], [int(s) for s in req["seeds"]])
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        y1, i1 = _read(cycles), _read(instructions)
        out.update(cpu_s=cpu, wall_s=wall, cycles=None if y0 is None else y1 - y0,
                   instructions=None if i0 is None else i1 - i0, src=os.path.dirname(reward_privacy.__file__))
        print(json.dumps(out), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
