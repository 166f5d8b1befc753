"""``reward-privacy baseline dqfn``: train DQFN on an MDP file, write its greedy policy's exact evaluation."""

from __future__ import annotations

import argparse

import numpy as np

from ..mdp import TabularMDP, save_npz


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("baseline", help="the paper's baselines (DQFN: DQN with functional noise)")
    bsub = p.add_subparsers(dest="baseline", required=True, metavar="BASELINE")
    q = bsub.add_parser("dqfn", help="train DQFN (SB3 DQN + GP functional noise) and evaluate the greedy policy")
    q.add_argument("--mdp", required=True, help="MDP .npz (keys P, R, start, gamma, horizon)")
    q.add_argument("--sigma", type=float, required=True, help="functional-noise standard deviation (0: plain DQN)")
    q.add_argument("--seed", type=int, default=0, help="seed of SB3, torch and the noise")
    q.add_argument("--timesteps", type=int, default=200_000, help="environment steps (the authors' 2e5)")
    q.add_argument("--learning-starts", type=int, default=50_000, help="random steps before learning (5e4)")
    q.add_argument("--target-update", type=int, default=10_000, help="hard target update interval (1e4)")
    q.add_argument("--gamma", type=float, default=0.99, help="DQN discount (the authors' 0.99, not the env's)")
    q.add_argument("--out", required=True, help="output .npz")
    q.set_defaults(func=run_dqfn)


def run_dqfn(args: argparse.Namespace) -> int:
    from ..baselines import dqfn  # torch / SB3 load only for this command

    mdp = TabularMDP.load(args.mdp)
    res = dqfn.train(
        mdp,
        sigma=args.sigma,
        seed=args.seed,
        total_timesteps=args.timesteps,
        learning_starts=args.learning_starts,
        target_update_interval=args.target_update,
        gamma=args.gamma,
    )
    d = res.diagnostics
    save_npz(  # no wall time in the file: same inputs -> same bytes
        args.out,
        policy=res.policy,
        state_occupancy=res.state_occupancy,
        state_action_occupancy=res.state_action_occupancy,
        expected_return=np.float64(res.expected_return),
        normalised_return=np.float64(d["normalised_return"]),
        curve=res.curve,
        sigma=np.float64(args.sigma),
        seed=np.int64(args.seed),
    )
    print(f"expected_return={res.expected_return:.6f} normalised={d['normalised_return']:.4f} "
          f"wall={d['wall_s']:.1f}s -> {args.out}")
    return 0
