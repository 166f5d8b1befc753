"""Rule figA_mm_modes: occupancy of several MM (W-1) solutions and of their mixture on Four Rooms."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import seaborn as sns  # noqa: E402

from reward_privacy import plotting  # noqa: E402
from reward_privacy.mdp import load_npz  # noqa: E402


def main(sm) -> None:
    plotting.setup()
    d = load_npz(sm.input.occ)
    shape = tuple(int(x) for x in d["grid_shape"])
    maps = [*d["modes"], d["mixture"]]
    titles = [f"mode {i + 1}" for i in range(len(d["modes"]))] + ["mixture"]
    vmax = float(np.max(maps))
    fig, axes = plt.subplots(1, len(maps), figsize=(2.2 * len(maps), 2.4), squeeze=False)
    for ax, m, t in zip(axes[0], maps, titles, strict=True):
        sns.heatmap(np.asarray(m).reshape(shape), ax=ax, cmap="magma", vmin=0, vmax=vmax, cbar=False,
                    square=True, xticklabels=False, yticklabels=False)
        ax.set_title(t)
    fig.tight_layout()
    plotting.savefig(fig, sm.output[0][: -len(".pdf")])


main(snakemake)  # noqa: F821
