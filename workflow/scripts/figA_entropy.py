"""Rule figA_entropy: causal entropy of the private policy vs r (MMBE betas, MEIR, MM) and vs the number
of MM^mix modes (mean over r >= 0.1 per seed, 95% bootstrap band)."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from reward_privacy import plotting  # noqa: E402

BETA = {"mmbe_tau_kl_b001": "MMBE beta=0.01", "mmbe_tau_kl_b005": "MMBE beta=0.05", "mmbe_tau_kl_b01": "MMBE beta=0.1",
        "mm_tau_kl": "MM (tau-KL)", "meir": "MEIR"}
MODES = {"w1_linear": 1, "mm_mix_w1_n2": 2, "mm_mix_w1_n3": 3, "mm_mix_w1_n4": 4, "mm_mix_w1_n5": 5}


def main(sm) -> None:
    plotting.setup()
    df = pd.read_csv(sm.input.curves[0])
    df = df[df["metric"] == "entropy"]
    envs = sorted(df["env"].unique())
    fig, axes = plt.subplots(1, 2, figsize=(7.0, 3.0))
    for env in envs[:1]:
        d = df[df["env"] == env]
        for algo, label in BETA.items():
            g = d[d["algorithm"] == algo].sort_values("r")
            if not g.empty:
                plotting.band(axes[0], g["r"], g["mean"], g["ci_low"], g["ci_high"], label=label)
        rows = []
        for algo, n in MODES.items():
            g = d[(d["algorithm"] == algo) & (d["r"] >= 0.1 - 1e-9)]
            if not g.empty:
                rows.append((n, g["mean"].mean(), g["ci_low"].mean(), g["ci_high"].mean()))
        if rows:
            a = np.array(rows)
            plotting.band(axes[1], a[:, 0], a[:, 1], a[:, 2], a[:, 3], label="MM^mix (W-1)")
        axes[0].set_title(f"{env}: entropy vs r")
        axes[1].set_title(f"{env}: entropy vs number of modes")
    axes[0].set_xlabel("reward constraint r")
    axes[0].set_ylabel("causal entropy (nats, discounted)")
    axes[1].set_xlabel("n_mix")
    for ax in axes:
        ax.legend()
    fig.tight_layout()
    plotting.savefig(fig, sm.output[0][: -len(".pdf")])


main(snakemake)  # noqa: F821
