"""Rule aggregate: per-run values of one experiment -> long CSVs.

runs:    one row per (env, algorithm, observer, seed, r, metric).
summary: mean over seeds x r (r >= min_fraction) with a 95% bootstrap CI over seeds (per-seed means).
curves:  per r, mean over seeds with a 95% bootstrap CI and min/max over seeds.
skipped: the (env, algorithm, seed) runs that SeedSkipped removed, with the reason.
"""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from reward_privacy.io_utils import read_json, write_csv  # noqa: E402
from reward_privacy.stats import bootstrap_ci  # noqa: E402

POLICY_METRICS = ("policy_return", "entropy", "lam", "constraint_slack", "constraint_slack_norm", "exact_gap",
                  "exact_gap_norm", "modes_min_slack")
KEYS = ["env", "algorithm", "observer"]


def run_rows(cfg):
    rows, skipped = [], []
    for env, seed, algo, obs in cfg["runs"]:
        if obs is None:
            meta = read_json(f"results/policies/{env}/{algo}/seed_{seed}.json")
            points = [] if meta["skipped"] else [{k: p[k] for k in ("r", *POLICY_METRICS) if k in p}
                                                 for p in meta["points"]]
        else:
            meta = read_json(f"results/observed/{env}/{algo}/{obs}/seed_{seed}.json")
            points = meta["runs"]
        if meta["skipped"]:
            skipped.append({"env": env, "algorithm": algo, "observer": obs or "", "seed": seed,
                            "reason": meta.get("reason", "")})
            continue
        for p in points:
            for metric, value in p.items():
                if metric != "r" and metric not in ("e_min", "policy_return_raw") and value is not None:
                    rows.append({"env": env, "algorithm": algo, "observer": obs or "", "seed": seed,
                                 "r": round(float(p["r"]), 6), "metric": metric, "value": value})
    return pd.DataFrame(rows, columns=["env", "algorithm", "observer", "seed", "r", "metric", "value"]), skipped


def summarise(df, cfg):
    b = cfg["bootstrap"]
    kept = df[df["r"] >= cfg["min_fraction"] - 1e-9]
    out = []
    for (env, algo, obs, metric), g in kept.groupby([*KEYS, "metric"], sort=True):
        per_seed = g.groupby("seed")["value"].mean().to_numpy(dtype=float)
        ci = bootstrap_ci(per_seed, n_boot=b["n_boot"], confidence=b["confidence"], seed=b["seed"])
        out.append({"env": env, "algorithm": algo, "observer": obs, "metric": metric, "mean": ci.mean,
                    "ci_low": ci.low, "ci_high": ci.high, "n_seeds": ci.n})
    return pd.DataFrame(out, columns=[*KEYS, "metric", "mean", "ci_low", "ci_high", "n_seeds"])


def curves(df, cfg):
    b = cfg["bootstrap"]
    out = []
    for (env, algo, obs, metric, r), g in df.groupby([*KEYS, "metric", "r"], sort=True):
        v = g["value"].to_numpy(dtype=float)
        ci = bootstrap_ci(v, n_boot=b["n_boot"], confidence=b["confidence"], seed=b["seed"])
        out.append({"env": env, "algorithm": algo, "observer": obs, "metric": metric, "r": r, "mean": ci.mean,
                    "ci_low": ci.low, "ci_high": ci.high, "min": float(np.nanmin(v)), "max": float(np.nanmax(v)),
                    "n_seeds": ci.n})
    return pd.DataFrame(out, columns=[*KEYS, "metric", "r", "mean", "ci_low", "ci_high", "min", "max", "n_seeds"])


def main(sm) -> None:
    cfg = sm.params.cfg
    df, skipped = run_rows(cfg)
    df = df.sort_values(["env", "algorithm", "observer", "seed", "r", "metric"], kind="stable")
    write_csv(sm.output.runs, df)
    write_csv(sm.output.summary, summarise(df, cfg))
    write_csv(sm.output.curves, curves(df, cfg))
    write_csv(sm.output.skipped, pd.DataFrame(skipped, columns=["env", "algorithm", "observer", "seed", "reason"]))
    print(f"[aggregate] {cfg['experiment']}: {len(df)} values, {len(skipped)} skipped runs", file=sys.stderr)
    for s in skipped:
        print(f"[aggregate] skipped: {s}", file=sys.stderr)


main(snakemake)  # noqa: F821
