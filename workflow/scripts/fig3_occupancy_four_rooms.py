"""Rule fig3: occupancy heat maps of DQFN, MM (tau, rho) and MEIR at the same constraint on Four Rooms."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402

from reward_privacy import plotting  # noqa: E402

TITLE = {"dqfn": "DQFN", "mm_tau": "MM (tau-KL)", "mm_rho": "MM (W-1 NN)", "meir": "MEIR"}


def main(sm) -> None:
    plotting.setup()
    df = pd.read_csv(sm.input.occ)
    names = list(dict.fromkeys(df["algorithm"]))
    fig, axes = plt.subplots(1, len(names), figsize=(2.6 * len(names), 2.6), squeeze=False)
    vmax = float(df["occupancy"].max())
    for ax, name in zip(axes[0], names, strict=True):
        g = df[df["algorithm"] == name]
        grid = np.zeros((g["row"].max() + 1, g["col"].max() + 1))
        grid[g["row"], g["col"]] = g["occupancy"]
        sns.heatmap(grid, ax=ax, cmap="magma", vmin=0, vmax=vmax, cbar=False, square=True,
                    xticklabels=False, yticklabels=False)
        ax.set_title(TITLE.get(name, name))
    fig.tight_layout()
    plotting.savefig(fig, sm.output[0][: -len(".pdf")])


main(snakemake)  # noqa: F821
