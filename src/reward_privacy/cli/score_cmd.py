"""``reward-privacy score``: Pearson, EPIC and rollout of a recovered reward, printed as JSON."""

from __future__ import annotations

import argparse
import json

import numpy as np

from .. import metrics, solvers
from ..io_utils import jsonable
from ..mdp import TabularMDP, load_npz


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("score", help="compare a recovered reward with the MDP's true reward (JSON on stdout)")
    p.add_argument("--mdp", required=True, help="MDP .npz")
    p.add_argument("--recovered", required=True, help="observer output .npz (key `reward`)")
    p.add_argument("--policy", default=None,
                   help="optional private-policy .npz: adds its own normalised return (`policy_return`, clipped and unclipped)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    mdp = TabularMDP.load(args.mdp)
    rec = load_npz(args.recovered, required=("reward",))["reward"]
    e_star, e_hat = solvers.optimal_return(mdp), solvers.baseline_return(mdp)
    out = metrics.score(mdp, rec, e_star=e_star, e_hat=e_hat)
    if args.policy is not None:
        pol = load_npz(args.policy)
        if "state_action_occupancy" in pol:
            E = solvers.expected_return(pol["state_action_occupancy"], mdp.reward_sa)
        elif "policy" in pol:
            E = solvers.expected_return(solvers.occupancy(mdp, pol["policy"]).state_action, mdp.reward_sa)
        else:
            raise ValueError(f"{args.policy}: needs key 'state_action_occupancy' or 'policy' (found {sorted(pol)})")
        u = (float(E) - e_hat) / (e_star - e_hat)
        out.update(policy_return=float(np.clip(u, 0.0, 1.0)), policy_return_unclipped=u)
    print(json.dumps(jsonable(out), sort_keys=True))
    return 0
