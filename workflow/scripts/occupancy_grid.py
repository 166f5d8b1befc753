"""Rule occupancy_grid: Figure 3's data, the state occupancies of DQFN, MM and MEIR at E_min = E_dp on the grid."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from reward_privacy.io_utils import write_csv  # noqa: E402
from reward_privacy.mdp import TabularMDP, load_npz  # noqa: E402


def main(sm) -> None:
    mdp = TabularMDP.load(sm.input.mdp)
    d = load_npz(sm.input.occ)
    rows, cols = mdp.grid_shape
    s = np.arange(mdp.n_states)
    out = []
    for name, occ in zip(d["names"].tolist(), d["state_occupancy"], strict=True):
        out.append(pd.DataFrame({"algorithm": name, "state": s, "row": s // cols, "col": s % cols,
                                 "occupancy": np.round(occ, 12), "start": np.round(mdp.start, 12)}))
    write_csv(sm.output[0], pd.concat(out, ignore_index=True))


main(snakemake)  # noqa: F821
