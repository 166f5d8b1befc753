"""Rule fig3: occupancy maps of DQFN, MM (tau, rho) and MEIR at the same constraint (E_min = E_dp) on Four Rooms.

Walls and doors come from the MDP (input mdp), the constraint level and returns from the dqfn_compare JSON
(input meta); both are optional, so the occupancy table alone still draws the maps.
"""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import pandas as pd  # noqa: E402

from reward_privacy import plotting  # noqa: E402
from reward_privacy.io_utils import read_json  # noqa: E402
from reward_privacy.mdp import TabularMDP  # noqa: E402

TITLE = {"dqfn": "DQFN", "mm_tau": "MM (tau-KL)", "mm_rho": "MM (W-1 NN)", "meir": "MEIR"}


def main(sm) -> None:
    plotting.setup()
    occ = pd.read_csv(sm.input.occ)
    keys = list(sm.input.keys())
    decor, label = None, "Figure 3"
    if "mdp" in keys:
        mdp = TabularMDP.load(sm.input.mdp)
        decor = plotting.grid_decor(mdp.P, mdp.start, mdp.state_reward, mdp.grid_shape)
        label = mdp.name.rsplit("-seed", 1)[0]
    meta = read_json(sm.input.meta) if "meta" in keys else None
    fig = plotting.occupancy_figure(occ, decor, meta, names=TITLE, env_label=label)
    plotting.savefig(fig, sm.output[0][: -len(".pdf")])


main(snakemake)  # noqa: F821
