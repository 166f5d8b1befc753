"""Frozen Lake: the authors' ``FrozenLake`` (``original_code.md`` section 1.3), seed-faithful.

- Map: gymnasium's ``generate_random_map(size, p=0.8, seed=seed)`` (its own seeded Generator; the
  authors used gymnasium 0.28.1, whose generator is the same code as gymnasium 1.x's).
- Dynamics: the slippery ``FrozenLakeEnv(desc, is_slippery=True)`` model read from ``env.unwrapped.P``:
  directions (a-1)%4, a, (a+1)%4 (0 Left, 1 Down, 2 Right, 3 Up), a move off the grid stays. The
  authors' gym 0.21 gives each of the three moves probability exactly 1/3; gymnasium 1.4 gives the two
  slips ``(1 - 1/3) / 2 = 0.33333333333333337``. We take the destinations from gymnasium and the
  gym 0.21 weight 1/3 each, so rows sum to 1 exactly as the authors' did.
- Holes are absorbing (``P[h, a, h] = 1``) with reward -1. The goal (last state) is made
  non-absorbing: its actions get the slippery moves of an ordinary bottom-right cell.
- Rewards: every non-hole cell (start and goal included) gets U(0, 1), drawn in row-major order,
  skipping holes, on the legacy stream inside ``temporary_seed(seed)``.
- Start uniform over non-hole cells; gamma 0.9, H 150; ``baseline="zero"`` (E_hat = 0).
"""

from __future__ import annotations

import numpy as np

from ..mdp import TabularMDP
from ._common import check_int
from ._seeding import LegacyStream

__all__ = ["GAMMA", "HORIZON", "SIZES", "PAPER_SIZES", "frozen_lake", "frozen_lake_map", "gymnasium_env"]

GAMMA = 0.9
HORIZON = 150
PAPER_SIZES = (5, 10)
SIZES = range(3, 21)  # any square map generate_random_map can make; the paper uses 5 and 10
_N_ACTIONS = 4


def frozen_lake_map(seed: int, size: int) -> list[str]:
    """gymnasium's random map (list of ``size`` strings over S, F, H, G) for ``seed``."""
    from gymnasium.envs.toy_text.frozen_lake import generate_random_map

    return generate_random_map(size=size, p=0.8, seed=seed)


def gymnasium_env(desc: list[str]):  # -> gymnasium FrozenLakeEnv
    """The slippery gymnasium ``FrozenLakeEnv`` for a map (unwrapped, no time limit)."""
    from gymnasium.envs.toy_text.frozen_lake import FrozenLakeEnv

    return FrozenLakeEnv(desc=desc, is_slippery=True)


def _destinations(desc: list[str]) -> np.ndarray:
    """dest[s, a, k]: the k-th of the 3 listed outcomes of ``env.P[s][a]`` (holes/goal: s itself)."""
    P_env = gymnasium_env(desc).P
    S = len(desc) * len(desc[0])
    dest = np.empty((S, _N_ACTIONS, 3), dtype=np.int64)
    for s in range(S):  # reading gymnasium's dict-of-lists model
        for a in range(_N_ACTIONS):
            outs = [int(t[1]) for t in P_env[s][a]]
            dest[s, a] = outs * 3 if len(outs) == 1 else outs
    return dest


def frozen_lake(seed: int, size: int = 5) -> TabularMDP:
    """The authors' Frozen Lake for ``seed`` on a ``size`` x ``size`` map.

    Returns a TabularMDP with P (S, 4, S), S = size**2, state reward (S,), start uniform over
    non-holes, gamma 0.9, horizon 150, grid_shape (size, size), baseline "zero".
    """
    seed = check_int("seed", seed, range(0, 2**32))
    size = check_int("size", size, SIZES)
    desc = frozen_lake_map(seed, size)
    grid = np.array([list(row) for row in desc])
    hole = (grid == "H").ravel()
    S = size * size

    dest = _destinations(desc)
    # The goal as an ordinary frozen cell: gymnasium's moves for the same map with G -> F.
    desc_f = desc[:-1] + [desc[-1][:-1] + "F"]
    dest[S - 1] = _destinations(desc_f)[S - 1]
    P = np.zeros((S, _N_ACTIONS, S))
    s_idx, a_idx = np.meshgrid(np.arange(S), np.arange(_N_ACTIONS), indexing="ij")
    for k in range(3):  # the three listed moves, 1/3 each (gym 0.21's weight)
        np.add.at(P, (s_idx, a_idx, dest[..., k]), 1.0 / 3.0)

    R = np.full(S, -1.0)
    stream = LegacyStream()
    with stream.temporary_seed(seed) as rs:
        R[~hole] = rs.random_sample(int((~hole).sum()))
    start = (~hole).astype(np.float64)
    start /= start.sum()
    return TabularMDP(
        P=P,
        reward=R,
        gamma=GAMMA,
        horizon=HORIZON,
        start=start,
        name=f"frozen_lake_{size}x{size}-seed{seed}",
        grid_shape=(size, size),
        baseline="zero",
    )
