"""Rules table_mce / table1: a paper table as long CSV (env, algorithm, metric, mean, ci_low, ci_high,
n_seeds, paper) plus markdown and LaTeX views (mean [95% CI] (paper))."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import pandas as pd  # noqa: E402
import yaml  # noqa: E402

from reward_privacy.io_utils import table_latex, table_markdown, write_csv, write_text  # noqa: E402

COLUMNS = ["env", "algorithm", "metric", "mean", "ci_low", "ci_high", "n_seeds", "paper"]


def long_table(summary, targets, rows, pearson_metric, env_map=None, observer=None):
    """Cells for every (env in the summary or the paper) x (paper row) x (pearson, epic)."""
    env_map = env_map or {}
    if observer is not None and "observer" in summary.columns:
        summary = summary[summary["observer"] == observer]
    envs = list(dict.fromkeys([*targets, *[env_map.get(e, e) for e in summary["env"].unique()]]))
    inv = {v: k for k, v in env_map.items()}
    out = []
    for env in envs:
        for row, algo in rows.items():
            for metric, src_metric in (("pearson", pearson_metric), ("epic", "epic")):
                sel = summary[(summary["env"] == inv.get(env, env)) & (summary["algorithm"] == algo)
                              & (summary["metric"] == src_metric)]
                paper = targets.get(env, {}).get(row, {}).get(metric)
                if sel.empty and paper is None:
                    continue
                s = sel.iloc[0] if not sel.empty else None
                out.append({"env": env, "algorithm": row, "metric": metric,
                            "mean": None if s is None else round(float(s["mean"]), 6),
                            "ci_low": None if s is None else round(float(s["ci_low"]), 6),
                            "ci_high": None if s is None else round(float(s["ci_high"]), 6),
                            "n_seeds": 0 if s is None else int(s["n_seeds"]), "paper": paper})
    return pd.DataFrame(out, columns=COLUMNS)


def wide(df):
    """One line per (env, algorithm): 'mean [lo, hi] (paper p)' for Pearson and EPIC."""
    lines = []
    for (env, algo), g in df.groupby(["env", "algorithm"], sort=False):
        row = {"env": env, "algorithm": algo}
        for _, c in g.iterrows():
            cell = "n/a" if pd.isna(c["mean"]) else f"{c['mean']:.2f} [{c['ci_low']:.2f}, {c['ci_high']:.2f}]"
            if not pd.isna(c["paper"]):
                cell += f" (paper {c['paper']:.2f})"
            row[c["metric"]] = cell
        lines.append(row)
    return pd.DataFrame(lines, columns=["env", "algorithm", "pearson", "epic"])


def write_all(sm, df, title, note):
    write_csv(sm.output.csv, df, COLUMNS)
    w = wide(df)
    write_text(sm.output.md, table_markdown(w, title=title, note=note))
    write_text(sm.output.tex, table_latex(w, caption=title, note=note))


def main(sm) -> None:
    if "cfg" in sm.params.keys():
        cfg = sm.params.cfg
        targets = yaml.safe_load(open(sm.input.targets))[cfg["targets_key"]]
        summary = pd.read_csv(sm.input.summary)
        skipped = pd.read_csv(sm.input.skipped)
        exp_obs = summary["observer"].dropna().unique().tolist()
        observer = "mce_paper" if "mce_paper" in exp_obs else (exp_obs[0] if exp_obs else None)
        metric = "pearson_abs" if cfg["pearson"] == "abs" else "pearson"
        df = long_table(summary, targets, cfg["rows"], metric, observer=observer)
        note = (f"Observer: {observer}, given the private policy's true occupancy. Mean over seeds and r in "
                "{0.1, ..., 1.0}; 95% percentile-bootstrap interval over seeds. "
                f"Pearson is {'|rho|' if metric == 'pearson_abs' else 'signed rho'}. "
                f"Skipped seeds (E- > E_hat): {len(skipped)}"
                + ("" if skipped.empty else " (" + "; ".join(
                    f"{r.env}/{r.algorithm}/seed {r.seed}" for r in skipped.itertuples()) + ")") + ".")
        write_all(sm, df, cfg["table"], note)
    else:
        targets = yaml.safe_load(open(sm.input.targets))["table1_mm_vs_dqfn"]
        summary = pd.read_csv(sm.input.summary)
        rows = {"dqfn": "dqfn", "mm_tau": "mm_tau", "mm_rho": "mm_rho"}
        df = long_table(summary, targets, rows, "pearson")
        note = ("DQFN's greedy policy; MM solved at E_min = E_dp (tau: tau-KL anti-reward; rho: state-action W-1 NN); "
                "MCE-IRL on each true occupancy. Signed Pearson and EPIC, mean over seeds x sigma; 95% bootstrap "
                "interval over seeds.")
        write_all(sm, df, "table1_vs_dqfn", note)


main(snakemake)  # noqa: F821
