"""An open grid world of any size, built directly as a sparse (CSR) MDP: the scaling benchmark's family.

- States: the cells of a ``side x side`` grid, state id ``s = i * side + j``; no walls.
- Actions: the four compass moves 0 up, 1 right, 2 down, 3 left. The intended move happens with
  probability ``1 - slip``, each of the three other moves with ``slip / 3``; a move off the grid leaves
  the agent in place (coinciding destinations are summed), so a row has 2 to 4 non-zeros.
- Reward (state-only): 1 at the goal cell (the corner ``(side-1, side-1)``) plus ``n_bumps`` seeded
  Gaussian bumps ``h_k exp(-|x - c_k|^2 / (2 w^2))`` with centres ``c_k`` uniform on the grid, heights
  ``h_k ~ U[-1, 1)`` and width ``w = max(1, side / 8)`` (cells).
- Start: uniform over the cells. Horizon H = 200, gamma = 0.99 by default.

The transitions are never dense: P is the CSR (S*A, S) matrix (``mdp.P_csr``), about 14 bytes per
non-zero, so S = 10^5 takes ~20 MB.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..mdp import TabularMDP
from ._common import ACTION_DELTAS, check_int

__all__ = ["GAMMA", "HORIZON", "N_BUMPS", "SLIP", "open_grid", "open_grid_transitions"]

GAMMA = 0.99
HORIZON = 200
SLIP = 0.2
N_BUMPS = 8
_SIDE_LIMIT = range(1, 10_001)


def open_grid_transitions(side: int, slip: float = SLIP) -> sp.csr_matrix:
    """CSR (S*A, S) of the open grid: row ``s*4 + a`` holds ``P[s, a, :]`` (S = side^2, A = 4)."""
    if not (0.0 <= float(slip) <= 1.0):
        raise ValueError(f"slip: {slip!r} is outside the allowed range [0, 1]")
    S, A = side * side, 4
    i, j = np.divmod(np.arange(S), side)
    ti = np.clip(i[:, None] + ACTION_DELTAS[None, :, 0], 0, side - 1)  # (S, M): row after move m
    tj = np.clip(j[:, None] + ACTION_DELTAS[None, :, 1], 0, side - 1)
    dest = ti * side + tj  # dest[s, m]
    probs = np.full((A, A), float(slip) / 3.0)  # probs[a, m]: move m under action a
    np.fill_diagonal(probs, 1.0 - float(slip))
    rows = np.broadcast_to(np.arange(S * A).reshape(S, A, 1), (S, A, A))  # [s, a, m] -> row s*A + a
    cols = np.broadcast_to(dest[:, None, :], (S, A, A))
    vals = np.broadcast_to(probs[None, :, :], (S, A, A))
    coo = sp.coo_matrix((vals.ravel(), (rows.ravel(), cols.ravel())), shape=(S * A, S))
    csr = coo.tocsr()  # duplicates (bounces onto the same cell) are summed
    csr.eliminate_zeros()  # slip 0 or 1: the moves of probability 0
    return csr


def open_grid(seed: int = 0, side: int = 10, slip: float = SLIP, horizon: int = HORIZON, gamma: float = GAMMA,
              n_bumps: int = N_BUMPS) -> TabularMDP:
    """The open ``side x side`` grid for ``seed`` (which draws the reward bumps); a sparse TabularMDP."""
    seed = check_int("seed", seed, range(0, 2**32))
    side = check_int("side", side, _SIDE_LIMIT)
    n_bumps = check_int("n_bumps", n_bumps, range(0, 1001))
    S = side * side
    rng = np.random.default_rng(seed)
    centres = rng.uniform(0.0, side, (n_bumps, 2))  # (K, 2) in (row, col) cell units
    heights = rng.uniform(-1.0, 1.0, n_bumps)
    width = max(1.0, side / 8.0)
    i, j = np.divmod(np.arange(S), side)
    reward = np.zeros(S)
    for (ci, cj), h in zip(centres, heights):
        reward += h * np.exp(-((i - ci) ** 2 + (j - cj) ** 2) / (2.0 * width**2))
    reward[S - 1] += 1.0
    return TabularMDP(
        P=open_grid_transitions(side, slip),
        reward=reward,
        gamma=gamma,
        horizon=horizon,
        start=np.full(S, 1.0 / S),
        name=f"open_grid_{side}x{side}_slip{slip:g}-seed{seed}",
        grid_shape=(side, side),
    )
