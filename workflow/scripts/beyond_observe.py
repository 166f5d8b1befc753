"""Rule task_observe: AIRL on demos of a saved private policy; |Pearson|, EPIC, rollout of r_hat."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

from reward_privacy.envs.tasks import make_task  # noqa: E402
from reward_privacy.experiments import airl_config, load_sac_policy, observe_task_policy, sac_learner  # noqa: E402
from reward_privacy.io_utils import read_json, write_json  # noqa: E402


def main(sm) -> None:
    w, p = sm.wildcards, sm.params.cfg
    seed = int(w.seed)
    plan = read_json(sm.input.plan)
    diag = plan["summary"]["diagnostics"]
    task = make_task(w.task, seed)
    policy = load_sac_policy(sm.input.model, p["demo_seed"])
    out = observe_task_policy(task, policy, e_star=diag["e_star"], e_hat=diag["e_hat"], n_demos=p["n_demos"],
                              demo_seed=p["demo_seed"], airl=airl_config(p["airl"]), learner=sac_learner(p["learner"]),
                              n_eval_episodes=p["n_eval_episodes"], seed=seed)
    write_json(sm.output[0], {"task": w.task, "planner": w.planner, "fraction": float(w.r), "seed": seed,
                              "params": p, **out})
    print(f"[task_observe] {w.task} {w.planner} r={w.r} seed {seed}: |pearson| {out['pearson_abs']:.3f} "
          f"epic {out['epic']:.3f} rollout {out['rollout']:.3f}", file=sys.stderr)


main(snakemake)  # noqa: F821
