"""``reward-privacy task-reference`` / ``task-plan``: the model-free planners on one continuous task.

``task-reference --task T --seed S --out DIR`` trains pi* (SAC) and writes ``DIR/reference_sac.zip`` and
``DIR/reference.json`` (E*, E_hat with standard errors). ``task-plan --task T --seed S --planner mm|meir
--fraction r --out run.json [--reference DIR] [--config overrides.json]`` plans one cell (training the
reference first unless ``--reference`` is given) and writes the return estimate, E_min, meets,
shortfall, the lambda trace, the budgets and the config (``--model-out M.zip`` also saves the policy's SB3
model, written atomically). ``--config`` is a JSON object of
:class:`~reward_privacy.planners.model_free.ModelFreeConfig` fields to override.
"""

from __future__ import annotations

import argparse
import dataclasses

from ..envs.tasks import task_names
from ..io_utils import read_json, write_json


def register(sub: argparse._SubParsersAction) -> None:
    r = sub.add_parser("task-reference", help="SAC reference policy and E*, E_hat of a continuous task")
    _common(r)
    r.add_argument("--out", required=True, help="output folder (reference_sac.zip, reference.json)")
    r.set_defaults(func=run_reference)
    p = sub.add_parser("task-plan", help="model-free MM / MEIR on a continuous task at one reward constraint")
    _common(p)
    p.add_argument("--planner", required=True, choices=("mm", "meir"))
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--fraction", type=float, help="r: E_min = E_hat + (E* - E_hat) r")
    g.add_argument("--e-min", type=float, help="reward constraint E_min")
    p.add_argument("--reference", default=None, help="folder written by task-reference (same task and seed)")
    p.add_argument("--out", required=True, help="output .json")
    p.add_argument("--model-out", default=None,
                   help="also save the private policy's SB3 model (.zip; load with experiments.load_sac_policy)")
    p.set_defaults(func=run_plan)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--task", required=True, help=f"one of {', '.join(task_names())}")
    p.add_argument("--seed", type=int, required=True, help="the task's reward seed and the learners' seed")
    p.add_argument("--config", default=None, help="JSON object of ModelFreeConfig fields to override")


def _config(path: str | None):
    from ..planners.model_free import ModelFreeConfig

    over = {} if path is None else read_json(path)
    if not isinstance(over, dict):
        raise ValueError(f"--config: {path!r} holds a {type(over).__name__}; expected a JSON object")
    return ModelFreeConfig().replace(**over)


def run_reference(args: argparse.Namespace) -> int:
    from ..planners import model_free as mf

    ref = mf.task_reference(args.task, args.seed, _config(args.config))
    mf.save_reference(ref, args.out)
    print(f"reference {args.task} seed {args.seed}: E* = {ref.e_star.mean:.6g} (se {ref.e_star.se:.3g}), "
          f"E_hat = {ref.e_hat.mean:.6g} (se {ref.e_hat.se:.3g}) -> {args.out}")
    return 0


def run_plan(args: argparse.Namespace) -> int:
    from ..planners import model_free as mf

    cfg = _config(args.config)
    ref = None
    if args.reference is not None:
        ref = mf.load_reference(args.reference)
        if (ref.task, ref.seed) != (args.task, args.seed):
            raise ValueError(f"--reference: {args.reference!r} is of task {ref.task!r} seed {ref.seed}; "
                             f"expected task {args.task!r} seed {args.seed}")
    res = mf.plan_task(args.task, args.planner, seed=args.seed, fraction=args.fraction, e_min=args.e_min,
                       config=cfg, ref=ref)
    out = res.summary()
    out["config"] = dataclasses.asdict(cfg)
    if args.model_out is not None:
        from pathlib import Path

        dest = Path(args.model_out)
        tmp = dest.with_name(f".{dest.stem}.tmp.zip")  # SB3 appends .zip to a name without it
        res.model.save(str(tmp))
        tmp.replace(dest)
        out["model"] = str(dest)
    write_json(args.out, out)
    print(f"{res.planner} {res.task} seed {res.seed}: return = {res.estimate.mean:.6g} (se {res.estimate.se:.3g}) "
          f"e_min = {res.e_min:.6g} meets = {res.meets} lam = {res.lam:.6g} -> {args.out}")
    return 0
