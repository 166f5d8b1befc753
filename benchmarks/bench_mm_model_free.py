"""Model-free MM (Algorithm 1) on point_rooms: which learner set-up meets E_min, measured.

One SAC reference (point_rooms, seed 0, the default ``reference_steps``), then MM at r = 0.5 under the
default ``ModelFreeConfig`` and under variants that each change one thing (a cold start, the raw
Lagrangian ``lam r + r-``, the cold ``learning_starts`` warm-up, a higher starting lambda), and MEIR
with and without a warm start. Each run reports its return estimate on the fixed 100 evaluation
episodes, whether it meets E_min (mean >= E_min - 2 se), lambda per round, the round returns and
anti-returns and its CPU seconds. Two worker processes, one torch thread each.

    .venv/bin/python benchmarks/bench_mm_model_free.py [--reference DIR] [--only NAME ...]

writes ``benchmarks/results/mm_model_free.json``. ``--reference DIR`` reuses a folder written by
``reward-privacy task-reference`` (same task and seed) instead of training one.
"""

from __future__ import annotations

import argparse
import dataclasses
import multiprocessing as mp
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import ROOT, write_json  # noqa: E402

TASK, SEED, FRACTION = "point_rooms", 0, 0.5
OUT = ROOT / "benchmarks" / "results" / "mm_model_free.json"
# name -> (planner, ModelFreeConfig overrides of the defaults, what it tests)
VARIANTS: dict[str, tuple[str, dict, str]] = {
    "mm_default": ("mm", {}, "the defaults: warm start, normalised Lagrangian, lambda from 30"),
    "mm_cold": ("mm", {"mm_warm_start": False}, "a fresh SAC instead of pi*'s nets"),
    "mm_raw_lagrangian": ("mm", {"mm_normalise": False}, "SAC on lam r + r- (not divided by 1 + lam)"),
    "mm_warm_learning_starts_1000": ("mm", {"warm_learning_starts": 1000},
                                     "the cold warm-up: 1000 uniform actions before training"),
    "mm_lam_init_100": ("mm", {"lam_init": 100.0, "dual_step": 40.0}, "lambda from 100, dual step 40"),
    "meir_default": ("meir", {}, "MEIR with the defaults"),
    "meir_cold": ("meir", {"meir_warm_start": False}, "MEIR trials from a fresh SAC"),
}


def _run(args: tuple[str, str, str, dict]) -> dict:
    name, ref_dir, planner, over = args
    import torch

    torch.set_num_threads(1)
    from reward_privacy.planners import model_free as mf

    cfg = mf.ModelFreeConfig().replace(**over)
    ref = mf.load_reference(ref_dir)
    p = mf.plan_task(TASK, planner, seed=SEED, fraction=FRACTION, config=cfg, ref=ref)
    s = p.summary()
    return {"name": name, "planner": planner, "overrides": over, "meets": s["meets"], "return_mean": s["return_mean"],
            "return_se": s["return_se"], "e_min": s["e_min"], "shortfall": s["shortfall"], "lam_trace": s["lam_trace"],
            "steps": s["steps"], "cpu_s": s["cpu_seconds"],
            **{k: s["diagnostics"][k] for k in ("round_return", "round_anti_return", "selected_round", "anti_return",
                                                 "meir_trials") if k in s["diagnostics"]}}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reference", default=None, help="a task-reference folder of point_rooms seed 0")
    ap.add_argument("--only", nargs="*", default=None, help=f"variants to run (default all: {', '.join(VARIANTS)})")
    a = ap.parse_args()
    names = list(VARIANTS) if not a.only else a.only
    bad = sorted(set(names) - set(VARIANTS))
    if bad:
        raise SystemExit(f"--only: {bad} unknown; expected names from {list(VARIANTS)}")
    import torch

    torch.set_num_threads(1)
    from reward_privacy.planners import model_free as mf

    with tempfile.TemporaryDirectory() as tmp:
        ref_dir = a.reference
        ref_cpu = None
        if ref_dir is None:
            t0 = time.process_time()
            ref = mf.task_reference(TASK, SEED, mf.ModelFreeConfig())
            ref_cpu = time.process_time() - t0
            ref_dir = str(Path(tmp) / "ref")
            mf.save_reference(ref, ref_dir)
        ref = mf.load_reference(ref_dir)
        jobs = [(n, ref_dir, VARIANTS[n][0], VARIANTS[n][1]) for n in names]
        with mp.get_context("spawn").Pool(2) as pool:
            rows = pool.map(_run, jobs, chunksize=1)
    for r in rows:
        r["tests"] = VARIANTS[r["name"]][2]
    write_json(OUT, {
        "task": TASK, "seed": SEED, "fraction": FRACTION, "defaults": dataclasses.asdict(mf.ModelFreeConfig()),
        "reference": {"e_star": ref.e_star.mean, "e_star_se": ref.e_star.se, "e_hat": ref.e_hat.mean,
                      "e_hat_se": ref.e_hat.se, "steps": ref.steps, "cpu_s": ref_cpu if ref_cpu is not None else ref.cpu_seconds},
        "runs": rows}, __file__)
    for r in rows:
        print(f"{r['name']:30s} meets={r['meets']!s:5s} return={r['return_mean']:8.3f} (se {r['return_se']:.3f}) "
              f"e_min={r['e_min']:.2f} cpu={r['cpu_s']:.0f}s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
