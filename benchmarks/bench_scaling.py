"""How cost grows with the number of states: wall time, CPU time and peak RSS against S.

Environment: ``envs.open_grid`` (an open side x side grid, 4 moves, slip 0.2, uniform start, seeded
reward bumps, gamma 0.99, H = 200), built and kept sparse (CSR (S*A, S)). Methods, each measured once
per size in a fresh subprocess (``--one``), single-threaded:

- ``soft_vi``: one soft VI at inverse temperature 250 (the policy (H, S, A) is the output);
- ``exact_mm``: ``planners.exact.solve`` at one constraint point, E_min = E_hat + 0.5 (E* - E_hat), for a
  seeded anti-reward U[0, 1) (S, A) (E* and E_hat computed before the clock starts);
- ``exact_mm_plan``: the same plus its PlanResult parts: the two deterministic policies, the Markov
  policy of their mixture (H, S, A) and its occupancy;
- ``reference``: ``planners.reference`` (E*, E_hat, MEIR at E* by bisection): what ``plan_grid``
  computes first when no reference is given;
- ``bisection_grid``: ``plan_grid(mdp, "mm", grid, ref=ref, anti_reward="tau_kl")`` over the 11-point
  grid with the library's defaults (stationary output, constraint repair, exact-gap diagnostics), the
  reference and tau-KL anti-reward computed before the clock starts;
- ``mce_paper``: one ``mce_paper.fit_batch`` run of exactly 1000 iterations (``linf_eps = 0``,
  ``grad_l2_eps = 0`` disable both stopping rules) on the soft-optimal (beta = 1) occupancy;
- ``mce_exact``: one ``mce_exact.fit`` (Newton with the exact S x S Hessian, at most 30 iterations) on
  the same kind of occupancy; its Hessian's tangents take 8 (H + 1)(S + 4) S bytes.

Peak RSS is the child's ``resource.getrusage(RUSAGE_SELF).ru_maxrss`` at the end (imports and setup
included; ``rss_setup_mb`` is the resident size just before the clock starts). The exponent per method
is the least-squares slope of log(wall) on log(S) over the sizes with S >= 1000 (S >= 300 for the
methods capped at S = 1024: ``bisection_grid``, ``mce_paper`` (1000 iterations: ~27 CPU-s at S = 1024),
``mce_exact``; each cap keeps the whole run near 10 minutes on a shared 2-core machine).

Writes ``benchmarks/results/scaling.json`` and ``figures/figA_scaling.{pdf,png}``.
Run: ``.venv/bin/python benchmarks/bench_scaling.py``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS",
             "VECLIB_MAXIMUM_THREADS", "BLIS_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import datetime  # noqa: E402
import json  # noqa: E402
import resource  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from _results import write_json  # noqa: E402  (benchmarks/_results.py; the script's folder is on sys.path)

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "scaling.json"
FIG = ROOT / "figures" / "figA_scaling"
SIDES = (10, 18, 32, 56, 100, 178, 316)  # S = side^2: 100 .. 99856
# the largest side each method is run at (time on one core, and mce_exact's S x S Hessian)
MAX_SIDE = {"soft_vi": 316, "exact_mm": 316, "exact_mm_plan": 316, "reference": 100, "bisection_grid": 32,
            "mce_paper": 32, "mce_exact": 32}
METHODS = tuple(MAX_SIDE)
TARGET = {"method": "exact_mm", "S": 316 * 316, "limit_s": 10.0}
SLIP, HORIZON, GAMMA = 0.2, 200, 0.99


def _rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def _soft_occ(mdp):
    from reward_privacy import solvers

    return solvers.solve(mdp, inverse_temperature=1.0).state_occupancy


def measure(method: str, side: int) -> dict:
    """Run ``method`` once on the side x side grid; setup before the clock, result after it."""
    from reward_privacy import planners, solvers
    from reward_privacy.envs.open_grid import open_grid
    from reward_privacy.observers import mce_exact, mce_paper
    from reward_privacy.planners import exact

    mdp = open_grid(0, side=side, slip=SLIP, horizon=HORIZON, gamma=GAMMA)
    S, A = mdp.n_states, mdp.n_actions
    info: dict = {}
    warm = open_grid(0, side=4, horizon=3)  # compile / load the numba kernels before the clock
    if method == "soft_vi":
        def run():
            solvers.soft_vi(mdp, inverse_temperature=250.0)
    elif method in ("exact_mm", "exact_mm_plan"):
        r_minus = np.random.default_rng(0).uniform(0.0, 1.0, (S, A))
        e_star, e_hat = solvers.optimal_return(mdp), solvers.baseline_return(mdp)
        e_min = e_hat + 0.5 * (e_star - e_hat)
        exact.solve(warm, np.ones((16, 4)), [solvers.baseline_return(warm)])
        info.update(e_min=e_min, e_star=e_star, e_hat=e_hat)

        def run():
            ex = exact.solve(mdp, r_minus, [e_min])
            info.update(steps=int(ex.steps[0]), certificate=float(ex.certificate[0]), lam=float(ex.lam[0]))
            if method == "exact_mm_plan":
                lo, hi, w = exact.policies(mdp, r_minus, ex, 0)
                pi = exact.markov_policy(mdp, lo, hi, w)
                solvers.occupancy(mdp, pi, stationary=False)
    elif method == "reference":
        def run():
            planners.reference(mdp)
    elif method == "bisection_grid":
        ref = planners.reference(mdp)
        grid = planners.constraint_grid(ref)
        from reward_privacy import anti_rewards

        anti = anti_rewards.make("tau_kl", mdp, ref, rng=np.random.default_rng(0))
        planners.plan_grid(warm, "mm", [solvers.baseline_return(warm)], anti_reward="tau_kl", skip_check="none")

        def run():
            out = planners.plan_grid(mdp, "mm", grid, ref=ref, anti_reward=anti, skip_check="none")
            info["iterations"] = [int(r.diagnostics.get("iterations", 0)) for r in out]
    elif method == "mce_paper":
        demo = _soft_occ(mdp)[None, :]
        mce_paper.fit_batch(warm, _soft_occ(warm)[None, :], [0], max_iter=2)

        def run():
            fit = mce_paper.fit_batch_info(mdp, demo, [0], max_iter=1000, linf_eps=0.0, grad_l2_eps=0.0)
            info["n_iter"] = int(fit.n_iter[0])
    elif method == "mce_exact":
        demo = _soft_occ(mdp)
        mce_exact.fit(warm, _soft_occ(warm), max_iter=2)
        info["hessian_bytes"] = mce_exact.hessian_bytes(mdp)

        def run():
            _, diag = mce_exact.fit(mdp, demo, max_iter=30)
            info.update(n_iter=int(diag["n_iter"]), converged=bool(diag["converged"]))
    else:
        raise ValueError(f"method: {method!r} is unknown; expected one of {METHODS}")
    rss0 = _rss_mb()
    c0, t0 = time.process_time(), time.perf_counter()
    run()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return {"method": method, "side": side, "S": S, "A": A, "H": HORIZON, "nnz": mdp.nnz, "wall_s": wall,
            "cpu_s": cpu, "peak_rss_mb": peak, "rss_setup_mb": rss0, **info}


def exponent(rows: list[dict], s_min: int = 1000, s_min_capped: int = 300) -> float | None:
    """Least-squares slope of log(wall) on log(S) over the rows with S >= s_min, or, for a method capped
    below that (fewer than 2 such rows), over S >= s_min_capped (None below 2 points)."""
    pts = [(r["S"], r["cpu_s"]) for r in rows if r["S"] >= s_min and r["cpu_s"] > 0]
    if len(pts) < 2:
        pts = [(r["S"], r["cpu_s"]) for r in rows if r["S"] >= s_min_capped and r["cpu_s"] > 0]
    if len(pts) < 2:
        return None
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def figure(result: dict, stem: Path) -> None:
    from reward_privacy import plotting

    plotting.setup()
    fig, (ax_t, ax_m) = plotting.plt.subplots(1, 2, figsize=(7.0, 2.8))
    for method in METHODS:
        rows = [r for r in result["measurements"] if r["method"] == method]
        if not rows:
            continue
        S = [r["S"] for r in rows]
        k = result["exponents"].get(method)
        label = f"{method} (S^{k:.2f})" if k is not None else method
        ax_t.loglog(S, [r["cpu_s"] for r in rows], "o-", ms=3, label=label)
        ax_m.loglog(S, [r["peak_rss_mb"] for r in rows], "o-", ms=3, label=method)
    ax_t.axhline(TARGET["limit_s"], color=plotting.PALETTE["threshold"], ls=":", lw=0.8)
    ax_t.set(xlabel="states S", ylabel="CPU time (s), one thread", title=f"open grid, A = 4, H = {HORIZON}")
    ax_m.set(xlabel="states S", ylabel="peak RSS (MB)", title="peak resident memory (process)")
    ax_t.legend(loc="upper left", frameon=False)
    plotting.savefig(fig, stem)
    plotting.plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--one", nargs=2, metavar=("METHOD", "SIDE"), help="(internal) measure one point, print JSON")
    ap.add_argument("--sides", type=int, nargs="+", default=list(SIDES))
    ap.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--figure", type=Path, default=FIG)
    ap.add_argument("--merge", action="store_true",
                    help="re-measure only --methods and replace their rows in the existing --out (each row "
                         "keeps its own date and load average)")
    args = ap.parse_args(argv)
    if args.one:
        print(json.dumps(measure(args.one[0], int(args.one[1]))))
        return 0
    from bench_core import machine_info  # noqa: E402  (same folder)

    rows = []
    for method in args.methods:
        for side in args.sides:
            if side > MAX_SIDE[method]:
                continue
            res = subprocess.run([sys.executable, __file__, "--one", method, str(side)], capture_output=True,
                                 text=True, env=os.environ | {"PYTHONPATH": os.environ.get("PYTHONPATH", "")})
            if res.returncode != 0:
                raise RuntimeError(f"{method} side {side} failed:\n{res.stderr[-3000:]}")
            row = json.loads(res.stdout.strip().splitlines()[-1])
            row["date_utc"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
            row["load_average_1m"] = os.getloadavg()[0]
            rows.append(row)
            print(f"{method:15s} S={row['S']:6d}  wall {row['wall_s']:8.3f} s  cpu {row['cpu_s']:8.3f} s  "
                  f"peak {row['peak_rss_mb']:7.0f} MB", flush=True)
    methods = list(args.methods)
    sides = list(args.sides)
    if args.merge:  # keep the other methods' rows (and their dates) from the existing file
        old = json.loads(args.out.read_text())
        rows = [r for r in old["measurements"] if r["method"] not in args.methods] + rows
        methods = list(dict.fromkeys([*old["exponents"], *args.methods]))
        sides = sorted({*old["environment"]["sides"], *sides})
    exps = {m: exponent([r for r in rows if r["method"] == m]) for m in methods}
    tgt = [r for r in rows if r["method"] == TARGET["method"] and r["S"] == TARGET["S"]]
    result = {
        "benchmark": "bench_scaling",
        "date_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "machine": machine_info(),
        "environment": {"name": "open_grid", "slip": SLIP, "horizon": HORIZON, "gamma": GAMMA, "A": 4,
                        "sides": sides},
        "max_side": MAX_SIDE,
        "memory": "peak_rss_mb: the measuring subprocess's ru_maxrss (imports and setup included)",
        "exponent_fit": ("least-squares slope of log(cpu_s) on log(S) over S >= 1000; over S >= 300 for a "
                         "method capped below 10^4 (bisection_grid, mce_paper, mce_exact)"),
        "exponents": exps,
        "target": {**TARGET, "measured_cpu_s": tgt[0]["cpu_s"] if tgt else None,
                   "met": bool(tgt and tgt[0]["cpu_s"] < TARGET["limit_s"])},
        "measurements": rows,
    }
    if args.merge:
        result["note"] = (f"rows of {sorted(args.methods)} re-measured on {result['date_utc']} (each row's "
                          "date_utc and load_average_1m); the others are those of the file before: "
                          + old.get("note", f"measured {old.get('date_utc')}"))
    write_json(args.out, result, __file__)
    figure(result, args.figure)
    print("exponents:", {k: (round(v, 2) if v is not None else None) for k, v in exps.items()})
    print(f"target: {TARGET['method']} at S = {TARGET['S']}: {result['target']['measured_cpu_s']} CPU-s "
          f"(< {TARGET['limit_s']} s: {result['target']['met']}); wrote {args.out} and {args.figure}.pdf/.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
