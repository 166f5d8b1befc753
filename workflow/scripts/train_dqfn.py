"""Rule dqfn_train: DQN with functional noise sigma; greedy policy, its exact occupancy and return."""
import sys
import time

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402
import torch  # noqa: E402

from reward_privacy import planners  # noqa: E402
from reward_privacy.baselines import dqfn  # noqa: E402
from reward_privacy.io_utils import load_dataclass, write_json  # noqa: E402
from reward_privacy.mdp import TabularMDP, save_npz  # noqa: E402


def main(sm) -> None:
    torch.set_num_threads(1)
    cfg = sm.params.cfg
    seed = int(sm.wildcards.seed)
    t0 = time.perf_counter()
    mdp = TabularMDP.load(sm.input.mdp)
    ref = load_dataclass(sm.input.ref, planners.Reference)
    res = dqfn.train(mdp, sigma=cfg["sigma"], seed=seed, **cfg["params"])
    save_npz(sm.output.npz, policy=np.asarray(res.policy), state_occupancy=np.asarray(res.state_occupancy),
             state_action_occupancy=np.asarray(res.state_action_occupancy), curve=np.asarray(res.curve))
    e_dp = float(res.expected_return)
    e_star, e_hat = float(ref.e_star), float(ref.e_hat)
    write_json(sm.output.meta, {"env": sm.wildcards.denv, "env_instance": cfg["env_instance"], "seed": seed,
                                "sigma": cfg["sigma"], "e_dp": e_dp, "e_star": e_star, "e_hat": e_hat,
                                "return_norm": (e_dp - e_hat) / (e_star - e_hat), "wall_s": time.perf_counter() - t0})
    print(f"[dqfn] {sm.wildcards.denv} sigma {cfg['sigma']} seed {seed}: E_dp={e_dp:.4g} "
          f"({time.perf_counter() - t0:.1f} s)", file=sys.stderr)


main(snakemake)  # noqa: F821
