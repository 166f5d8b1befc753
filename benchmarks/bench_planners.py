"""Planner timings on the paper's environments -> benchmarks/results/planners.json.

MM (bisection, primal-dual, discounted LP over the 11-point grid; the finite-horizon LP at r = 0.5) and
MEIR over the grid, on Random MDP seed 9, Frozen Lake 5x5 seed 0, Four Rooms 13x13 seed 43, with the
tau-KL anti-reward (n_iter 750) and Jensen-Shannon (n_iter 101). Targets: the grid under 1 s on the
small environments and under 5 s on Four Rooms 13x13; the discounted LP under 50 ms at 169 x 4.

Run: ``.venv/bin/python benchmarks/bench_planners.py [--env NAME ...] [--finite-lp-large]``
(``--env`` reruns some environments and keeps the others' rows from the existing JSON). On Four Rooms the
primal-dual search is capped at ``--pd-cap-large`` evaluations per point (it converges slowly there), and
the finite-horizon LP (HiGHS on 169 x 4 x 500 variables) runs only with ``--finite-lp-large``: it ran
over 14 minutes without finishing here, so ``make bench`` would not end; ``planners.exact`` is the
exact MM solver there (``bench_exact_all.py``). ``--skip-finite-lp-large`` (the default) is kept.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

from _results import write_json  # benchmarks/_results.py
from reward_privacy import anti_rewards, envs, planners
from reward_privacy.planners import lp as LP

ENVS = (("random_mdp", 9), ("frozen_lake_5x5", 0), ("four_rooms_13x13", 43))


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def bench_env(name: str, seed: int, finite_lp: bool, pd_cap: int | None = None) -> dict:
    mdp = envs.make(name, seed)
    ref, t_ref = _timed(lambda: planners.reference(mdp))
    grid = planners.constraint_grid(ref)
    row: dict = {"env": name, "seed": seed, "S": mdp.n_states, "A": mdp.n_actions, "H": mdp.horizon,
                 "e_star": ref.e_star, "e_hat": ref.e_hat, "reference_s": t_ref}
    meir, t = _timed(lambda: planners.plan_grid(mdp, "meir", grid, ref=ref))
    row["meir_grid_s"] = t
    row["meir_iterations"] = [r.diagnostics["iterations"] for r in meir]
    for anti_name in ("tau_kl", "jensen_shannon"):
        anti, t_anti = _timed(lambda: anti_rewards.make(anti_name, mdp, ref, rng=0))
        d: dict = {"anti_reward_s": t_anti, "e_minus": anti.e_minus}
        pts = grid if anti.e_minus <= grid[0] else grid[grid >= anti.e_minus]
        d["n_points"] = int(pts.size)
        for method in ("bisection", "primal_dual", "lp_discounted"):
            kw = {"n_iter": pd_cap} if (method == "primal_dual" and pd_cap) else {}
            res, t = _timed(lambda: planners.plan_grid(mdp, "mm", pts, ref=ref, anti_reward=anti, method=method, **kw))
            if method != "lp_discounted":
                d[f"{method}_converged"] = [r.diagnostics["converged"] for r in res]
                if kw:
                    d[f"{method}_n_iter_cap"] = pd_cap
            d[f"{method}_grid_s"] = t
            d[f"{method}_lams"] = [r.lam for r in res]
            if method != "lp_discounted":
                d[f"{method}_iterations"] = [r.diagnostics["iterations"] for r in res]
                d[f"{method}_min_slack_stationary"] = min(r.diagnostics["constraint_slack"] for r in res)
            else:
                d["lp_discounted_solve_ms"] = [1e3 * r.diagnostics["lp_seconds"] for r in res]
        if finite_lp:
            e = float(planners.constraint_grid(ref, [0.5])[0])
            b = planners.plan(mdp, "mm", e_min=e, ref=ref, anti_reward=anti)
            for lp_method in ("highs", "highs-ipm"):
                try:
                    l = LP.solve_finite(mdp, anti.reward, b.diagnostics["e_search"], method=lp_method)
                except RuntimeError as exc:
                    d[f"finite_lp_{lp_method}_error"] = str(exc)
                    continue
                d["finite_lp_method"] = lp_method
                d["finite_lp_s"] = l.seconds
                d["finite_lp_objective"] = l.objective
                d["finite_lp_lam_at_r0.5"] = l.lam
                d["bisection_objective_at_r0.5"] = b.diagnostics["objective_search"]
                d["bisection_lam_at_r0.5"] = b.lam
                d["lp_gap_rel_at_r0.5"] = (l.objective - b.diagnostics["objective_search"]) / abs(l.objective)
                break
        row[anti_name] = d
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--finite-lp-large", action="store_true",
                    help="also the finite-horizon LP (HiGHS) on Four Rooms: unbounded time")
    ap.add_argument("--skip-finite-lp-large", action="store_true", help="no finite-horizon LP on Four Rooms (the default)")
    ap.add_argument("--env", action="append", help="only these environments (default: all three)")
    ap.add_argument("--pd-cap-large", type=int, default=200, help="primal-dual evaluations cap on Four Rooms")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "planners.json"))
    args = ap.parse_args(argv)
    prev = json.loads(Path(args.out).read_text())["results"] if Path(args.out).exists() else []
    rows = []
    for name, seed in ENVS:
        if args.env and name not in args.env:
            rows.extend(r for r in prev if r["env"] == name)
            continue
        large = name.startswith("four")
        rows.append(bench_env(name, seed, finite_lp=not large or (args.finite_lp_large and not args.skip_finite_lp_large),
                              pd_cap=args.pd_cap_large if large else None))
        r = rows[-1]
        print(f"{name}: MEIR grid {r['meir_grid_s']:.3f}s, MM tau_kl grid {r['tau_kl']['bisection_grid_s']:.3f}s, "
              f"primal-dual {r['tau_kl']['primal_dual_grid_s']:.3f}s, "
              f"LP (discounted) max {max(r['tau_kl']['lp_discounted_solve_ms']):.1f} ms", flush=True)
    out = {"machine": platform.platform(), "python": platform.python_version(), "numpy": np.__version__,
           "targets": {"grid_small_s": 1.0, "grid_four_rooms_13x13_s": 5.0, "lp_discounted_169x4_ms": 50.0},
           "results": rows}
    write_json(args.out, out, __file__, indent=1, sort_keys=False, default=float)
    print(f"-> {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
