"""``reward-privacy baseline dqfn``: train DQFN on an MDP file, write its greedy policy's exact evaluation."""

from __future__ import annotations

import argparse

import numpy as np

from .. import progress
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
    b = bsub.add_parser(
        "dqfn-batch",
        help="train DQFN for every (sigma, seed) of a grid in one lockstep batch (dqfn_batched.train_batch)",
    )
    b.add_argument("--mdp", required=True, help="MDP .npz (keys P, R, start, gamma, horizon)")
    b.add_argument("--sigmas", type=float, nargs="+", required=True, help="noise levels (0: plain DQN)")
    b.add_argument("--seeds", type=int, nargs="+", required=True, help="seeds (every sigma x every seed)")
    b.add_argument("--timesteps", type=int, default=200_000, help="environment steps (the authors' 2e5)")
    b.add_argument("--learning-starts", type=int, default=50_000, help="random steps before learning (5e4)")
    b.add_argument("--target-update", type=int, default=10_000, help="hard target update interval (1e4)")
    b.add_argument("--gamma", type=float, default=0.99, help="DQN discount (the authors' 0.99, not the env's)")
    b.add_argument("--out", required=True,
                   help="output path template with {sigma} and {seed}, e.g. runs/dqfn_s{sigma}_seed{seed}.npz")
    b.set_defaults(func=run_dqfn_batch)


def _save_result(path: str, res, sigma: float, seed: int) -> None:
    """The .npz of one DQFN run (no wall time in the file: same inputs -> same bytes)."""
    save_npz(
        path,
        policy=res.policy,
        state_occupancy=res.state_occupancy,
        state_action_occupancy=res.state_action_occupancy,
        expected_return=np.float64(res.expected_return),
        normalised_return=np.float64(res.diagnostics["normalised_return"]),
        curve=res.curve,
        sigma=np.float64(sigma),
        seed=np.int64(seed),
    )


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
        progress=progress.auto(),
    )
    d = res.diagnostics
    _save_result(args.out, res, args.sigma, args.seed)
    print(f"expected_return={res.expected_return:.6f} normalised={d['normalised_return']:.4f} "
          f"wall={d['wall_s']:.1f}s -> {args.out}")
    return 0


def run_dqfn_batch(args: argparse.Namespace) -> int:
    from ..baselines import dqfn_batched  # torch loads only for this command

    if "{sigma}" not in args.out or "{seed}" not in args.out:
        raise ValueError(f"out: {args.out!r} is not allowed; expected a template containing {{sigma}} and {{seed}}")
    mdp = TabularMDP.load(args.mdp)
    grid = dqfn_batched.train_grid(
        mdp,
        sigmas=args.sigmas,
        seeds=args.seeds,
        total_timesteps=args.timesteps,
        learning_starts=args.learning_starts,
        target_update_interval=args.target_update,
        gamma=args.gamma,
        progress=progress.auto(),
    )
    for (sigma, seed), res in grid.items():
        path = args.out.format(sigma=f"{sigma:g}", seed=seed)
        _save_result(path, res, sigma, seed)
        print(f"sigma={sigma:g} seed={seed}: expected_return={res.expected_return:.6f} "
              f"normalised={res.diagnostics['normalised_return']:.4f} -> {path}")
    wall = next(iter(grid.values())).diagnostics["wall_s"]
    print(f"{len(grid)} runs in one batch: wall={wall:.1f}s")
    return 0
