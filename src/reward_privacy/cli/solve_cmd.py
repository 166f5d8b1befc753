"""``reward-privacy solve``: the inverse-temperature soft-optimal policy of an MDP file."""

from __future__ import annotations

import argparse

from .. import solvers
from ..mdp import TabularMDP, save_npz


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("solve", help="finite-horizon soft VI policy, occupancy and returns of an MDP file")
    p.add_argument("--mdp", required=True, help="MDP .npz (keys P, R, start, gamma, horizon)")
    p.add_argument("--inverse-temperature", type=float, default=250.0, help="soft VI inverse temperature")
    p.add_argument("--out", required=True, help="output .npz")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not args.inverse_temperature > 0:
        raise ValueError(f"--inverse-temperature: {args.inverse_temperature!r}; must be > 0")
    mdp = TabularMDP.load(args.mdp)
    sol = solvers.solve(mdp, inverse_temperature=args.inverse_temperature)
    uni = solvers.occupancy(mdp, solvers.uniform_policy(mdp), stationary=True)
    save_npz(
        args.out,
        policy=sol.policy,
        expected_return=sol.expected_return,
        state_occupancy=sol.state_occupancy,
        state_action_occupancy=sol.state_action_occupancy,
        uniform_return=solvers.expected_return(uni.state_action, mdp.reward_sa),
        inverse_temperature=args.inverse_temperature,
    )
    print(f"expected_return={sol.expected_return:.6f} -> {args.out}")
    return 0
