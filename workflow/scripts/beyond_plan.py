"""Rule task_plan: a model-free private policy at E_min(r); its summary, SB3 zip and state visitation."""
import dataclasses
import io
import sys
from pathlib import Path

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402

from reward_privacy.beyond import visitation_histogram  # noqa: E402
from reward_privacy.envs.tasks import make_task  # noqa: E402
from reward_privacy.experiments import model_free_config  # noqa: E402
from reward_privacy.io_utils import write_json  # noqa: E402
from reward_privacy.mdp import atomic_write_bytes  # noqa: E402
from reward_privacy.planners.model_free import load_reference, plan_task  # noqa: E402
from reward_privacy.task_rollout import rollouts  # noqa: E402


def main(sm) -> None:
    w = sm.wildcards
    seed, r = int(w.seed), float(w.r)
    cfg = model_free_config(sm.params.cfg["model_free"])
    task = make_task(w.task, seed)
    ref = load_reference(str(Path(sm.input.meta).parent))
    plan = plan_task(task, w.planner, seed=seed, fraction=r, config=cfg, ref=ref)
    tmp = Path(sm.output.model).with_suffix(".tmp.zip")
    plan.model.save(str(tmp))
    tmp.replace(sm.output.model)
    # The private policy's fixed evaluation episodes (the ones its estimate comes from), binned.
    ep = rollouts(task, plan.policy, cfg.n_eval_episodes, cfg.eval_seed)
    counts, e0, e1 = visitation_histogram(ep.states, int(sm.params.cfg["bins"]), task.state_low, task.state_high)
    buf = io.BytesIO()
    np.savez(buf, counts=counts, x0_edges=e0, x1_edges=e1, n_states=np.int64(len(ep.states)))
    atomic_write_bytes(sm.output.visits, buf.getvalue())
    write_json(sm.output.plan, {"task": w.task, "planner": w.planner, "fraction": r, "seed": seed,
                                "summary": plan.summary(), "config": dataclasses.asdict(cfg)})
    print(f"[task_plan] {w.task} {w.planner} r={r} seed {seed}: return {plan.estimate.mean:.4g} "
          f"(E_min {plan.e_min:.4g}, meets {plan.meets}; {plan.cpu_seconds:.1f} CPU s)", file=sys.stderr)


main(snakemake)  # noqa: F821
