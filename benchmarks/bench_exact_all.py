"""The exact MM solver on every (environment, seed) of the paper profile -> benchmarks/results/exact_all.json.

For each pair of ``config/paper.yaml`` (the union of every experiment's ``envs`` and of DQFN's instances x
seeds): the reference, the tau-KL anti-reward, then ``planners.exact.solve`` at the 11 constraint points
``planners.constraint_grid(planners.reference(mdp))`` (its CPU seconds, ``time.process_time``, best of
``--repeats``), and ``plan_grid(method="exact")`` on the same points, whose returned Markov policy is checked:
return >= E_min - 1e-9 max(1, |E_min|), the breakpoint search converged, and the dual certificate
``bound - objective`` within [-1e-9, 1e-9] of the dual's scale ``max(1, |objective|, lambda* |E_min|)`` (the
bound ``D(lambda*) = V(lambda*) - lambda* E_min`` is a difference of numbers of that size). The certificate
relative to ``max(1, |objective|)`` alone is recorded too (``max_cert_rel_objective``).

Run: ``.venv/bin/python benchmarks/bench_exact_all.py [--repeats 3] [--out PATH]``.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np
import yaml

from reward_privacy import anti_rewards, envs, planners
from reward_privacy.planners import exact

from _results import write_json  # noqa: E402  (benchmarks/_results.py; the script's folder is on sys.path)

REPO = Path(__file__).resolve().parents[1]
OUT = Path(__file__).parent / "results" / "exact_all.json"
FEAS_TOL = 1e-9
CERT_TOL = 1e-9


def paper_pairs(config: Path = REPO / "config" / "paper.yaml") -> list[tuple[str, int]]:
    """Sorted (env key, seed) of every experiment and of DQFN's instances in the profile."""
    cfg = yaml.safe_load(config.read_text())
    pairs = {(env, int(s)) for x in cfg["experiments"].values() for env, seeds in x["envs"].items() for s in seeds}
    pairs |= {(inst, int(s)) for inst in cfg["dqfn"]["envs"].values() for s in cfg["dqfn"]["seeds"]}
    return sorted(pairs)


def make_env(key: str, seed: int, config: Path = REPO / "config" / "paper.yaml"):
    spec = yaml.safe_load(config.read_text())["envs"][key]
    return envs.make(spec["make"], seed, **(spec.get("params") or {}))


def run_pair(key: str, seed: int, repeats: int = 1) -> dict:
    """Solve and check the 11 points of one pair; every check's worst value is in the record."""
    mdp = make_env(key, seed)
    ref = planners.reference(mdp)
    anti = anti_rewards.make("tau_kl", mdp, ref, rng=seed)
    e_mins = planners.constraint_grid(ref)
    cpu = []
    for _ in range(repeats):  # the solver alone, timed (plan_grid below solves again, untimed)
        t0 = time.process_time()
        exact.solve(mdp, anti.reward, e_mins)
        cpu.append(time.process_time() - t0)
    plans = planners.plan_grid(mdp, "mm", e_mins, ref=ref, anti_reward=anti, method="exact", skip_check="none")
    d = [p.diagnostics for p in plans]
    slack = np.array([(p.expected_return - p.e_min) / max(1.0, abs(p.e_min)) for p in plans])
    gap = np.array([x["exact_bound"] - x["exact_objective"] for x in d])
    dual_scale = np.array([max(1.0, abs(x["exact_objective"]), x["exact_lam"] * abs(p.e_min))
                           for x, p in zip(d, plans)])
    cert = gap / dual_scale
    converged = all(x["converged"] for x in d)
    return {
        "env": key, "seed": seed, "S": mdp.n_states, "A": mdp.n_actions, "H": mdp.horizon, "gamma": mdp.gamma,
        "cpu_seconds_11_points": min(cpu) if cpu else None, "steps_max": max(x["exact_steps"] for x in d),
        "lam_max": max(x["exact_lam"] for x in d), "converged": converged,
        "min_rel_slack": float(slack.min()), "min_cert_rel_dual": float(cert.min()),
        "max_cert_rel_dual": float(cert.max()),
        "max_cert_rel_objective": float(np.max(gap / np.maximum(1.0, np.abs([x["exact_objective"] for x in d])))),
        "ok": bool(converged and slack.min() >= -FEAS_TOL and -CERT_TOL <= cert.min() and cert.max() <= CERT_TOL),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="timed solves per pair (the best is kept)")
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args()
    rows = []
    for key, seed in paper_pairs():
        rows.append(run_pair(key, seed, args.repeats))
        r = rows[-1]
        print(f"{key:18s} seed {seed:4d}: {r['cpu_seconds_11_points']:.3f} s, {r['steps_max']} steps, "
              f"ok={r['ok']}", flush=True)
    by_env: dict[str, list[float]] = {}
    for r in rows:
        by_env.setdefault(r["env"], []).append(r["cpu_seconds_11_points"])
    summary = {e: {"median_s": float(np.median(v)), "max_s": float(np.max(v)), "n_seeds": len(v)}
               for e, v in sorted(by_env.items())}
    write_json(args.out, {
        "machine": {"python": platform.python_version(), "numpy": np.__version__, "platform": platform.platform(),
                    "note": "shared 2-core machine: CPU seconds (time.process_time), best of the repeats"},
        "tolerances": {"feasibility_rel": FEAS_TOL, "certificate_rel": CERT_TOL},
        "all_ok": all(r["ok"] for r in rows), "n_pairs": len(rows), "by_env": summary, "pairs": rows,
    }, __file__)
    print(f"{len(rows)} pairs, all ok: {all(r['ok'] for r in rows)} -> {args.out}")
    return 0 if all(r["ok"] for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
