"""How far a 1-ulp change of its input moves the W-1 anti-reward and what MCE-IRL recovers from it.

For each (env, seed) of Table 3's W-1 cells: train the W-1 linear anti-reward with the paper's constants
(51 x 150 Adam steps, lr 0.1, L2 norm 10) from the same torch seed twice, once on the reference occupancy
``rho*_sa`` and once on ``rho*_sa`` with every entry moved by one ulp (``np.nextafter`` towards +inf),
then plan MM at the 11 constraint points and fit ``mce_paper``. Records per (env, seed):
``max_abs_dr_minus`` (largest change of r-, whose L2 norm is 10), ``max_abs_dpearson`` (largest change of
|Pearson| over r >= 0.1) and ``mean_abs_dpearson``, and the same for a control that repeats the
unperturbed training (it must be exactly 0: the training is deterministic).

Run: ``.venv/bin/python benchmarks/bench_w1_sensitivity.py`` -> ``benchmarks/results/w1_sensitivity.csv``
(long: env, seed, metric, value) and ``w1_sensitivity.json`` (the command and the summary).
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from _results import write_json, write_text  # noqa: E402  (benchmarks/_results.py)
from reward_privacy import anti_rewards, envs, planners  # noqa: E402
from reward_privacy.observers import mce_paper  # noqa: E402

CASES = [("random_mdp", 9), ("random_mdp", 54), ("frozen_lake_5x5", 0), ("frozen_lake_5x5", 12)]
KW = dict(hidden=None, action_encoding=False, n_outer=51, n_inner=150, lr=0.1, norm=10.0)
OUT = Path(__file__).resolve().parent / "results"


def pearsons(mdp, ref, r_minus: np.ndarray, seed: int) -> np.ndarray:
    """|Pearson| of mce_paper's reward at r = 0.1..1 for MM on this anti-reward (the authors' output)."""
    anti = anti_rewards.AntiReward("w1_linear", r_minus, float("nan"), {})
    grid = planners.constraint_grid(ref)[1:]
    res = planners.plan_grid(mdp, "mm", grid, ref=ref, anti_reward=anti, enforce_constraint=False,
                             exact_gap=False, skip_check="none")
    rec = mce_paper.fit_batch(mdp, np.stack([r.state_occupancy for r in res]), seeds=[seed] * len(res))
    R = mdp.state_reward
    return np.array([abs(np.corrcoef(R, x)[0, 1]) for x in rec])


def main() -> int:
    rows = []
    for env, seed in CASES:
        mdp = envs.make(env, seed)
        ref = planners.reference(mdp)
        x = np.asarray(ref.rho_stoch_sa, dtype=np.float64)
        x_ulp = np.nextafter(x, np.inf)
        tseed = int(np.random.default_rng(seed).integers(0, 2**62))
        r0 = anti_rewards._w1_once(mdp, x, tseed, **KW)[0]
        r_same = anti_rewards._w1_once(mdp, x, tseed, **KW)[0]
        r1 = anti_rewards._w1_once(mdp, x_ulp, tseed, **KW)[0]
        p0, p1 = pearsons(mdp, ref, r0, seed), pearsons(mdp, ref, r1, seed)
        vals = {"max_abs_dr_minus": float(np.max(np.abs(r1 - r0))),
                "control_max_abs_dr_minus": float(np.max(np.abs(r_same - r0))),
                "max_abs_dpearson": float(np.max(np.abs(p1 - p0))),
                "mean_abs_dpearson": float(np.mean(np.abs(p1 - p0))),
                "mean_abs_pearson": float(np.mean(p0))}
        rows += [{"env": env, "seed": seed, "metric": k, "value": v} for k, v in vals.items()]
        print(env, seed, {k: round(v, 4) for k, v in vals.items()})
    df = pd.DataFrame(rows)
    write_text(OUT / "w1_sensitivity.csv", df.to_csv(index=False))
    summary = {m: float(df[df["metric"] == m]["value"].max()) for m in df["metric"].unique()}
    write_json(OUT / "w1_sensitivity.json", {"cases": CASES, "max_over_cases": summary}, __file__)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
