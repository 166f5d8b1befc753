"""``reward-privacy observe``: run an observer on a policy file's demonstrations, write the recovered reward."""

from __future__ import annotations

import argparse

import numpy as np

from .. import observers, progress, rollout
from ..mdp import TabularMDP, load_npz, save_npz


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("observe", help="recover a reward from a policy's occupancy or sampled demonstrations")
    p.add_argument("--mdp", required=True, help="MDP .npz (keys P, R, start, gamma, horizon)")
    p.add_argument("--policy", required=True, help="policy .npz (keys state_occupancy and/or policy)")
    p.add_argument("--observer", required=True, choices=observers.names(), help="observer name")
    p.add_argument("--demos", type=int, default=None,
                   help="sample N trajectories from the file's `policy` (default: use its `state_occupancy`)")
    p.add_argument("--seed", type=int, default=0, help="seed of the observer and of the sampled demonstrations")
    p.add_argument("--out", required=True, help="output .npz (key `reward`, plus `state_reward`)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.seed < 0:
        raise ValueError(f"--seed: {args.seed!r}; must be >= 0")
    mdp = TabularMDP.load(args.mdp)
    pol = load_npz(args.policy)
    if args.demos is None:
        if "state_occupancy" not in pol:
            raise ValueError(f"{args.policy}: no key 'state_occupancy' (found {sorted(pol)}); give --demos N to sample")
        demos = {"state_occupancy": pol["state_occupancy"]}
    else:
        if args.demos < 1:
            raise ValueError(f"--demos: {args.demos!r}; must be >= 1")
        if "policy" not in pol:
            raise ValueError(f"{args.policy}: no key 'policy' (found {sorted(pol)}); needed to sample --demos")
        # The demonstrations' stream is separate from the observer's own seed use.
        rng = np.random.default_rng([int(args.seed), 1])
        demos = {"trajectories": rollout.sample_trajectories(mdp, pol["policy"], args.demos, rng)}
    res = observers.observe(args.observer, mdp, seed=args.seed, progress=progress.auto(), **demos)
    save_npz(args.out, reward=res.reward, state_reward=res.state_reward, observer=np.str_(res.name))
    print(f"observer={res.name} -> {args.out}")
    return 0
