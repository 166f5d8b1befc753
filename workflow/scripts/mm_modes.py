"""Rule mm_modes: MM^mix at one constraint point; the per-mode occupancies and their mixture."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402

from reward_privacy import planners  # noqa: E402
from reward_privacy.io_utils import load_dataclass  # noqa: E402
from reward_privacy.mdp import TabularMDP, save_npz  # noqa: E402


def main(sm) -> None:
    cfg = sm.params.cfg
    seed = int(snakemake.config["figures"]["modes"]["seed"])  # noqa: F821
    mdp = TabularMDP.load(sm.input.mdp)
    ref = load_dataclass(sm.input.ref, planners.Reference)
    e_min = float(planners.constraint_grid(ref, [cfg["fraction"]])[0])
    res = planners.plan_grid(mdp, "mm_mix", [e_min], ref=ref, anti_reward=cfg["anti_reward"],
                             n_modes=int(cfg["n_modes"]), seed=seed, method=cfg["method"],
                             anti_params=cfg["anti_params"])[0]
    modes = np.stack([np.asarray(m.state_occupancy) for m in res.modes])
    save_npz(sm.output[0], modes=modes, mixture=np.asarray(res.state_occupancy),
             grid_shape=np.asarray(mdp.grid_shape), e_min=np.asarray(e_min),
             mode_returns=np.asarray([float(m.expected_return) for m in res.modes]),
             mixture_return=np.asarray(float(res.expected_return)))
    print(f"[mm_modes] {len(res.modes)} modes at E_min={e_min:.4g}", file=sys.stderr)


main(snakemake)  # noqa: F821
