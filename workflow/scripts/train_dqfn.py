"""Rule dqfn_train: DQN with functional noise at every sigma of one (env, seed), trained in lockstep;
greedy policies, their exact occupancies and returns (one npz + json per sigma)."""
import sys
import time

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402
import torch  # noqa: E402

from reward_privacy import planners  # noqa: E402
from reward_privacy.baselines import dqfn_batched  # noqa: E402
from reward_privacy.io_utils import load_dataclass, write_json  # noqa: E402
from reward_privacy.mdp import TabularMDP, save_npz  # noqa: E402


def main(sm) -> None:
    torch.set_num_threads(1)
    cfg = sm.params.cfg
    seed = int(sm.wildcards.seed)
    sigmas = list(cfg["sigmas"])
    t0 = time.perf_counter()
    mdp = TabularMDP.load(sm.input.mdp)
    ref = load_dataclass(sm.input.ref, planners.Reference)
    results = dqfn_batched.train_batch(mdp, sigmas=sigmas, seeds=[seed] * len(sigmas), **cfg["params"])
    wall = time.perf_counter() - t0
    e_star, e_hat = float(ref.e_star), float(ref.e_hat)
    for sigma, res, npz, meta in zip(sigmas, results, sm.output.npz, sm.output.meta):
        save_npz(npz, policy=np.asarray(res.policy), state_occupancy=np.asarray(res.state_occupancy),
                 state_action_occupancy=np.asarray(res.state_action_occupancy), curve=np.asarray(res.curve))
        e_dp = float(res.expected_return)
        write_json(meta, {"env": sm.wildcards.denv, "env_instance": cfg["env_instance"], "seed": seed,
                          "sigma": float(sigma), "e_dp": e_dp, "e_star": e_star, "e_hat": e_hat,
                          "return_norm": (e_dp - e_hat) / (e_star - e_hat), "batch_wall_s": wall})
        print(f"[dqfn] {sm.wildcards.denv} sigma {sigma} seed {seed}: E_dp={e_dp:.4g}", file=sys.stderr)
    print(f"[dqfn] {len(sigmas)} runs in {wall:.1f} s", file=sys.stderr)


main(snakemake)  # noqa: F821
