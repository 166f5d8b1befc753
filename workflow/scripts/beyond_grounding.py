"""Rule grounding: the model-free MM (PPO) against the exact MM on one paper MDP, r and PPO seed."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

from reward_privacy import envs  # noqa: E402
from reward_privacy.experiments import grounding_cell, model_free_config  # noqa: E402
from reward_privacy.io_utils import write_json  # noqa: E402


def main(sm) -> None:
    w, p = sm.wildcards, sm.params.cfg
    seed, r = int(w.seed), float(w.r)
    mdp = envs.make(w.env, p["env_seed"])
    out = grounding_cell(mdp, r, seed, model_free_config(p["model_free"], "grounding.model_free"),
                         observer=p["observer"], observer_params=p["observer_params"])
    write_json(sm.output[0], {"env": w.env, "env_seed": p["env_seed"], "r": r, "seed": seed, "params": p, **out})
    print(f"[grounding] {w.env} r={r} seed {seed}: gap {out.get('objective_gap_frac')} return_ok "
          f"{out.get('return_ok')} tv {out.get('occupancy_tv')}", file=sys.stderr)


main(snakemake)  # noqa: F821
