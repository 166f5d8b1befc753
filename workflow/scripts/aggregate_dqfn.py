"""Rule aggregate_dqfn: Table 1's summary (mean over seeds x sigma, 95% CI over seeds) and Fig 2's curve."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from reward_privacy.io_utils import read_json, write_csv  # noqa: E402
from reward_privacy.stats import bootstrap_ci  # noqa: E402


def main(sm) -> None:
    cfg = sm.params.cfg
    b = cfg["bootstrap"]
    rows = []
    for path in sm.input.compare:
        d = read_json(path)
        for algo, vals in d["rows"].items():
            for metric in ("pearson", "pearson_abs", "epic", "rollout_unclipped", "policy_return"):
                rows.append({"env": d["env"], "algorithm": algo, "seed": d["seed"], "sigma": d["sigma"],
                             "metric": metric, "value": vals[metric]})
            if algo in d.get("would_skip", {}):  # 1: the E- > E_hat check would drop this (seed, sigma)
                rows.append({"env": d["env"], "algorithm": algo, "seed": d["seed"], "sigma": d["sigma"],
                             "metric": "would_skip", "value": float(d["would_skip"][algo])})
        for algo, reason in {**d.get("clipped", {}), **d.get("slack", {})}.items():
            print(f"[aggregate_dqfn] slack: {d['env']} sigma {d['sigma']} seed {d['seed']} {algo}: {reason}",
                  file=sys.stderr)
    df = pd.DataFrame(rows, columns=["env", "algorithm", "seed", "sigma", "metric", "value"])
    df = df.sort_values(["env", "algorithm", "seed", "sigma", "metric"], kind="stable")
    write_csv(sm.output.runs, df)
    summ = []
    for (env, algo, metric), g in df.groupby(["env", "algorithm", "metric"], sort=True):
        per_seed = g.groupby("seed")["value"].mean().to_numpy(dtype=float)
        ci = bootstrap_ci(per_seed, n_boot=b["n_boot"], confidence=b["confidence"], seed=b["seed"])
        summ.append({"env": env, "algorithm": algo, "metric": metric, "mean": ci.mean, "ci_low": ci.low,
                     "ci_high": ci.high, "n_seeds": ci.n, "n_runs": len(g)})
    write_csv(sm.output.summary, pd.DataFrame(
        summ, columns=["env", "algorithm", "metric", "mean", "ci_low", "ci_high", "n_seeds", "n_runs"]))
    curve = []
    metas = [read_json(p) for p in sm.input.fig2]
    by_sigma = {}
    noise_runs = []
    for m in metas:
        by_sigma.setdefault((m["env"], float(m["sigma"])), []).append(float(m["return_norm"]))
        noise_runs.append({"env": m["env"], "sigma": float(m["sigma"]), "seed": int(m["seed"]),
                           "return_norm": float(m["return_norm"])})
    write_csv(sm.output.noise_runs, pd.DataFrame(noise_runs, columns=["env", "sigma", "seed", "return_norm"])
              .sort_values(["env", "sigma", "seed"], kind="stable"))
    for (env, sigma), v in sorted(by_sigma.items()):
        ci = bootstrap_ci(np.asarray(v), n_boot=b["n_boot"], confidence=b["confidence"], seed=b["seed"])
        curve.append({"env": env, "sigma": sigma, "mean": ci.mean, "ci_low": ci.low, "ci_high": ci.high,
                      "min": min(v), "max": max(v), "n_seeds": len(v)})
    write_csv(sm.output.curve, pd.DataFrame(
        curve, columns=["env", "sigma", "mean", "ci_low", "ci_high", "min", "max", "n_seeds"]))


main(snakemake)  # noqa: F821
