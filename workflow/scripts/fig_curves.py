"""Rule fig_curves: Figures 4, 5, 6 and the MMBE / MM^mix appendix figure from the aggregated curves.

x = r (E_min normalised); y = returns normalised to [0, 1]: the private policy's own return and the true
return of the observer's optimal policy for its recovered reward; dashed diagonal = reward threshold;
bands = 95% bootstrap intervals over seeds. Figure 6: each panel's title and the legend name its
deception-aware observer (IRL^max on the grid worlds, IRL^random on Random MDP and Cyber Security).
"""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from reward_privacy import plotting  # noqa: E402

LABEL = {"meir": "MEIR", "mm_tau_kl": "MM (tau-KL)", "mm_tau_kl_deceived": "MM (tau-KL)",
         "mmbe_tau_kl_b01": "MMBE (beta=0.1)", "w1_linear": "MM (W-1)", "mm_mix_w1_n5": "MM^mix (5 modes)"}
OBS = {"mce_paper": "MCE-IRL", "iq_learn": "IQ-Learn", "irl_max": "IRL^max", "irl_random": "IRL^random"}


def load(path):
    df = pd.read_csv(path, keep_default_na=False, na_values=[""])
    df["observer"] = df["observer"].fillna("")
    return df


def panel(ax, df, env, series, title):
    plotting.threshold_diagonal(ax)
    d = df[df["env"] == env]
    for algo, observer, metric, label, ls in series:
        g = d[(d["algorithm"] == algo) & (d["observer"] == observer) & (d["metric"] == metric)].sort_values("r")
        if g.empty:
            continue
        plotting.band(ax, g["r"], g["mean"], g["ci_low"], g["ci_high"], label=label, ls=ls)
    ax.set_title(title)
    ax.set_xlabel("reward constraint r (E_min normalised)")
    ax.set_ylabel("normalised true return")
    ax.set_ylim(-0.05, 1.05)


def curve_figure(frames, series_fn, stem, title_fn=None):
    """frames: list of (curves DataFrame, env); one panel each; one legend with every panel's labels."""
    n = max(len(frames), 1)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.0), squeeze=False)
    for ax, (df, env) in zip(axes[0], frames, strict=False):
        panel(ax, df, env, series_fn(df, env), title_fn(df, env) if title_fn else env)
    if not frames:
        axes[0][0].text(0.5, 0.5, "no runs in this profile", ha="center")
    plotting.figure_legend(fig, axes[0])
    fig.tight_layout()
    plotting.savefig(fig, stem)


def meir_vs_mm(observer):
    def series(df, env):
        out = []
        for algo in ("meir", "mm_tau_kl"):
            out.append((algo, observer, "policy_return", LABEL[algo], "-"))
            out.append((algo, observer, "rollout", f"{OBS[observer]} on {LABEL[algo]}", ":"))
        return out
    return series


def aware_observers(df, env):
    """The deception-aware observers of an env's panel (IRL^max / IRL^random), plain MCE-IRL excluded."""
    return [o for o in sorted(df[df["env"] == env]["observer"].unique()) if o and o != "mce_paper"]


def deceived_title(df, env):
    """Figure 6's panel title: the env and its deception-aware observer."""
    obs = aware_observers(df, env)
    return f"{env}: observer {', '.join(OBS.get(o, o) for o in obs)}" if obs else env


def deceived(df, env):
    obs = [o for o in sorted(df[df["env"] == env]["observer"].unique()) if o]
    out = [("mm_tau_kl_deceived", obs[0] if obs else "", "policy_return", "MM (tau-KL)", "-")]
    out += [("mm_tau_kl_deceived", o, "rollout", f"{OBS.get(o, o)} on MM", ":") for o in obs]
    return out


def mmbe(df, env):
    out = []
    for algo in ("mm_tau_kl", "mmbe_tau_kl_b01", "w1_linear", "mm_mix_w1_n5"):
        out.append((algo, "mce_paper", "policy_return", LABEL[algo], "-"))
        out.append((algo, "mce_paper", "rollout", f"MCE-IRL on {LABEL[algo]}", ":"))
    return out


def envs_of(df):
    return [(df, e) for e in sorted(df["env"].unique())]


def main(sm) -> None:
    plotting.setup()
    iq, mce, dmax, drand, mb = (load(p) for p in sm.input.curves)
    curve_figure(envs_of(iq), meir_vs_mm("iq_learn"), sm.output[0][: -len(".pdf")])
    curve_figure(envs_of(mce), meir_vs_mm("mce_paper"), sm.output[2][: -len(".pdf")])
    curve_figure(envs_of(dmax) + envs_of(drand), deceived, sm.output[4][: -len(".pdf")], deceived_title)
    curve_figure(envs_of(mb), mmbe, sm.output[6][: -len(".pdf")])


main(snakemake)  # noqa: F821
