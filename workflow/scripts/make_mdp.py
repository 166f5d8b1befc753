"""Rule mdp: build one environment instance and its reference quantities."""
import sys
import time

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

from reward_privacy import envs, planners  # noqa: E402
from reward_privacy.io_utils import save_dataclass, write_json  # noqa: E402


def main(sm) -> None:
    cfg = sm.params.env
    seed = int(sm.wildcards.seed)
    t0 = time.perf_counter()
    mdp = envs.make(cfg["make"], seed, **cfg["params"])
    mdp.save(sm.output.mdp)
    print(f"[mdp] {cfg['key']} seed {seed}: S={mdp.n_states} A={mdp.n_actions} H={mdp.horizon}", file=sys.stderr)
    ref = planners.reference(mdp)
    save_dataclass(sm.output.ref, ref)
    write_json(sm.output.summary, {
        "env": cfg["key"], "make": cfg["make"], "params": cfg["params"], "seed": seed,
        "n_states": mdp.n_states, "n_actions": mdp.n_actions, "horizon": mdp.horizon, "gamma": mdp.gamma,
        "e_star": float(ref.e_star), "e_hat": float(ref.e_hat),
    })
    print(f"[mdp] E*={float(ref.e_star):.6g} E_hat={float(ref.e_hat):.6g} ({time.perf_counter() - t0:.1f} s)",
          file=sys.stderr)


main(snakemake)  # noqa: F821
