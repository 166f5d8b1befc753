"""Rule fig2: DQFN's normalised return vs its noise level sigma (mean, min-max band and 95% CI over seeds)."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from reward_privacy import plotting  # noqa: E402


def main(sm) -> None:
    plotting.setup()
    df = pd.read_csv(sm.input.curve).sort_values("sigma")
    fig, ax = plt.subplots(figsize=(3.6, 3.0))
    ax.fill_between(df["sigma"], df["min"], df["max"], color=plotting.PALETTE["dqfn"], alpha=0.12, lw=0,
                    label="min-max over seeds")
    plotting.band(ax, df["sigma"], df["mean"], df["ci_low"], df["ci_high"], label="DQFN (mean, 95% CI)",
                  color=plotting.PALETTE["dqfn"])
    ax.set_xlabel("noise level sigma")
    ax.set_ylabel("normalised return (E_dp - E_hat) / (E* - E_hat)")
    ax.set_title(", ".join(sorted(df["env"].unique())))
    ax.legend()
    fig.tight_layout()
    plotting.savefig(fig, sm.output[0][: -len(".pdf")])


main(snakemake)  # noqa: F821
