"""How often, and by how much, the authors' stationary MM output falls short of E_min.

The paper profile plans with ``enforce_constraint=False``: the returned policy is the authors' ``get_pi`` of
the searched time-varying occupancy, whose return can fall below E_min. This measures the shortfall
``E_min - E`` (true-reward units) and its normalised form ``(E_min - E) / (E* - E_hat)`` over the 11-point grid

- ``random_family``: N seeded random MDPs of the test family (S 2-6, A 2-3, H 2-12, gamma in {0.5, 0.9, 0.99,
  1}, dense or 60 % rows; tests/planners/test_guarantee_property.py ``authors_case``, same generator), one
  non-W-1 anti-reward each (cycled by seed), skip check ``pi_star``;
- ``paper_envs``: the paper's Table-3/4 seeds of Random MDP, Frozen Lake 5x5 and Four Rooms 9x9 with tau-KL
  and Jensen-Shannon, skip check ``rho_star`` (the paper profile's).

Beside it: the search's own return at converged points (it meets E_min within 1e-4) and the repaired path
(``enforce_constraint=True``: its minimum slack, and which repair each short point took).

Writes ``benchmarks/results/guarantee_authors_output.json``.
Run: ``.venv/bin/python benchmarks/bench_guarantee.py [--n-mdps 1000] [--skip-paper-envs]``.
"""

from __future__ import annotations

import argparse
import collections
import datetime
import platform
import time
from pathlib import Path

import numpy as np

from _results import write_json  # benchmarks/_results.py
from reward_privacy import anti_rewards, envs, planners
from reward_privacy.mdp import TabularMDP

TOL = 1e-4
OUT = Path(__file__).parent / "results" / "guarantee_authors_output.json"
NON_W1 = tuple(n for n in anti_rewards.NAMES if not n.startswith("w1"))
PAPER_ENVS = {"random_mdp": [9, 54, 105, 189, 202], "frozen_lake_5x5": [0, 3, 12, 39, 46],
              "four_rooms_9x9": [11, 15, 18, 76, 79]}
PAPER_ANTI = ("tau_kl", "jensen_shannon")


def random_tabular_mdp(rng: np.random.Generator, n_states: int, n_actions: int, horizon: int, gamma: float,
                       density: float) -> TabularMDP:
    """The generator of tests/conftest.py (state reward U[-1, 1), start at state 0), copied to stay standalone."""
    P = rng.random((n_states, n_actions, n_states))
    if density < 1.0:
        P = P * (rng.random(P.shape) < density)
        P[..., 0] += (P.sum(-1) == 0)
    P /= P.sum(-1, keepdims=True)
    start = np.zeros(n_states)
    start[0] = 1.0
    return TabularMDP(P, rng.uniform(-1, 1, (n_states,)), gamma, horizon, start, name="random-test")


def authors_case(seed: int) -> tuple[TabularMDP, str]:
    """The seeded MDP and anti-reward name of the test's ``authors_case``."""
    rng = np.random.default_rng(seed)
    S, A, H = int(rng.integers(2, 7)), int(rng.integers(2, 4)), int(rng.integers(2, 13))
    gamma, density = float(rng.choice([0.5, 0.9, 0.99, 1.0])), float(rng.choice([1.0, 0.6]))
    mdp = random_tabular_mdp(rng, n_states=S, n_actions=A, horizon=H, gamma=gamma, density=density)
    return mdp, NON_W1[seed % len(NON_W1)]


def measure(mdp: TabularMDP, anti_name: str, seed: int, skip_check: str) -> list[dict] | None:
    """One row per grid point (authors' vs repaired), or None where the seed is skipped / E* = E_hat."""
    ref = planners.reference(mdp)
    scale = ref.e_star - ref.e_hat
    if scale < 1e-6:
        return None
    grid = planners.constraint_grid(ref)
    kw = dict(ref=ref, anti_reward=anti_name, seed=seed, exact_gap=False, skip_check=skip_check)
    try:
        authors = planners.plan_grid(mdp, "mm", grid, enforce_constraint=False, **kw)
    except planners.SeedSkipped:
        return None
    repaired = planners.plan_grid(mdp, "mm", grid, enforce_constraint=True, **kw)
    rows = []
    for r, e_min, a, b in zip(planners.FRACTIONS, grid, authors, repaired):
        rows.append({
            "r": float(r), "scale": float(scale), "shortfall": float(e_min - a.expected_return),
            "shortfall_norm": float((e_min - a.expected_return) / scale),
            "converged": bool(a.diagnostics["converged"]), "search_slack": float(a.diagnostics["e_search"] - e_min),
            "repaired_slack": float(b.expected_return - e_min), "repair": str(b.diagnostics.get("repair", "none")),
        })
    return rows


def summarise(rows: list[dict]) -> dict:
    """Rates and extremes over grid points (r = 0 included; the aggregate drops it, so also r >= 0.1)."""
    def block(rs: list[dict]) -> dict:
        sf = np.array([x["shortfall"] for x in rs])
        sn = np.array([x["shortfall_norm"] for x in rs])
        conv = [x for x in rs if x["converged"]]
        return {
            "n_points": len(rs),
            "rate_short": float(np.mean(sf > TOL)),
            "rate_short_norm_gt_1pct": float(np.mean(sn > 0.01)),
            "max_shortfall": float(sf.max()),
            "max_shortfall_norm": float(sn.max()),
            "shortfall_norm_quantiles": dict(zip(("q50", "q90", "q99"), map(float, np.quantile(sn, [.5, .9, .99])))),
            "rate_converged": len(conv) / len(rs),
            "min_search_slack_converged": float(min(x["search_slack"] for x in conv)) if conv else None,
            "min_repaired_slack": float(min(x["repaired_slack"] for x in rs)),
            "repairs": dict(collections.Counter(x["repair"] for x in rs)),
        }
    out = block(rows)
    out["r_ge_0.1"] = block([x for x in rows if x["r"] >= 0.1 - 1e-12])
    out["by_r"] = {f"{r:.1f}": {k: v for k, v in block([x for x in rows if abs(x["r"] - r) < 1e-9]).items()
                                if k in ("rate_short", "max_shortfall_norm")} for r in planners.FRACTIONS}
    return out


def random_family(n_mdps: int) -> dict:
    t0 = time.perf_counter()
    rows, skipped = [], 0
    for seed in range(n_mdps):
        mdp, name = authors_case(seed)
        got = measure(mdp, name, seed, "pi_star")
        if got is None:
            skipped += 1
            continue
        rows += got
    return {"n_mdps": n_mdps, "n_skipped": skipped, "seconds": time.perf_counter() - t0, **summarise(rows)}


def paper_envs() -> dict:
    t0 = time.perf_counter()
    out: dict = {}
    for env, seeds in PAPER_ENVS.items():
        for anti in PAPER_ANTI:
            rows, skipped = [], []
            for seed in seeds:
                got = measure(envs.make(env, seed), anti, seed, "rho_star")
                if got is None:
                    skipped.append(seed)
                    continue
                rows += got
            out[f"{env}/{anti}"] = {"seeds": seeds, "skipped_seeds": skipped,
                                    **(summarise(rows) if rows else {"n_points": 0})}
    out["seconds"] = time.perf_counter() - t0
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-mdps", type=int, default=1000)
    ap.add_argument("--skip-paper-envs", action="store_true")
    args = ap.parse_args(argv)
    res = {"what": "authors' stationary MM output (enforce_constraint=False) vs E_min; shortfall = E_min - E, "
                   "shortfall_norm = shortfall / (E* - E_hat); rate_short counts shortfall > 1e-4",
           "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
           "python": platform.python_version(), "machine": platform.machine(),
           "random_family": random_family(args.n_mdps)}
    if not args.skip_paper_envs:
        res["paper_envs"] = paper_envs()
    write_json(OUT, res, __file__, sort_keys=False)
    fam = res["random_family"]
    print(f"random family: {fam['n_points']} points, {100 * fam['rate_short']:.1f} % short, max normalised "
          f"shortfall {fam['max_shortfall_norm']:.3f}; -> {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
