"""``reward-privacy plan``: a private (MM, MMBE, MM^mix) or MEIR policy of an MDP file at one E_min."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from .. import anti_rewards, planners
from ..mdp import TabularMDP, save_npz


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plan", help="plan MM / MEIR / MMBE / MM^mix at one reward constraint")
    p.add_argument("--mdp", required=True, help="MDP .npz (keys P, R, start, gamma, horizon)")
    p.add_argument("--planner", required=True, choices=planners.PLANNERS)
    p.add_argument("--anti-reward", default=None, choices=anti_rewards.NAMES,
                   help="anti-reward (MM, MMBE; MM^mix: w1_linear or w1_nn)")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--e-min", type=float, help="reward constraint E_min")
    g.add_argument("--fraction", type=float, help="r: E_min = E_hat + (E* - E_hat) r")
    p.add_argument("--method", default="bisection", choices=planners.METHODS)
    p.add_argument("--beta", type=float, default=None, help="MMBE Boltzmann temperature")
    p.add_argument("--modes", type=int, default=None, help="MM^mix number of modes")
    p.add_argument("--seed", type=int, required=True, help="seeds the anti-reward(s)")
    p.add_argument("--out", required=True, help="output .npz")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.fraction is not None and not 0.0 <= args.fraction <= 1.0:
        raise ValueError(f"--fraction: {args.fraction!r} is outside [0, 1] (E_min = E_hat + (E* - E_hat) r)")
    mdp = TabularMDP.load(args.mdp)
    ref = planners.reference(mdp)
    e_min = args.e_min if args.e_min is not None else float(planners.constraint_grid(ref, [args.fraction])[0])
    try:
        res = planners.plan(mdp, args.planner, e_min=e_min, ref=ref, anti_reward=args.anti_reward,
                            method=args.method, beta=args.beta, n_modes=args.modes, seed=args.seed)
    except planners.SeedSkipped as exc:
        print(f"reward-privacy plan: skipped: {exc}", file=sys.stderr)
        return 3
    save_npz(
        args.out,
        policy=res.policy,
        state_occupancy=res.state_occupancy,
        state_action_occupancy=res.state_action_occupancy,
        expected_return=np.float64(res.expected_return),
        lam=np.float64(res.lam),
        e_min=np.float64(res.e_min),
        e_star=np.float64(ref.e_star),
        e_hat=np.float64(ref.e_hat),
        entropy=np.float64(res.entropy),
        planner=np.str_(res.planner),
        anti_reward=np.str_(res.anti_reward or ""),
        e_minus=np.float64(res.diagnostics.get("e_minus", np.nan)),
    )
    print(f"{res.planner}: expected_return={res.expected_return:.6f} e_min={res.e_min:.6f} lam={res.lam:.6g} "
          f"-> {args.out}")
    return 0
