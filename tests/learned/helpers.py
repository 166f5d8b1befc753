"""Shared helpers for the learned-component tests."""

from __future__ import annotations

import numpy as np

from reward_privacy import solvers
from reward_privacy.mdp import TabularMDP


def normalised_rollout(mdp: TabularMDP, reward: np.ndarray) -> float:
    """(J - E_hat)/(E* - E_hat) of the inverse-temperature-250 policy of ``reward`` (unclipped)."""
    J = solvers.solve(mdp, reward, inverse_temperature=250).expected_return
    e_star, e_hat = solvers.optimal_return(mdp), solvers.baseline_return(mdp)
    return (J - e_hat) / (e_star - e_hat)


def grid_mdp(size: int = 5, slip: float = 0.1, horizon: int = 30, gamma: float = 0.9) -> TabularMDP:
    """A size x size grid, 4 moves (slip to a uniform random move w.p. ``slip``), start at (0, 0),
    reward +1 in the far corner and -1 in the near-diagonal cells: a reward that matters."""
    S = size * size
    rc = np.stack(np.divmod(np.arange(S), size), axis=1)
    moves = np.array([[-1, 0], [1, 0], [0, -1], [0, 1]])
    nxt = np.clip(rc[:, None, :] + moves[None], 0, size - 1)  # (S, 4, 2)
    s2 = nxt[..., 0] * size + nxt[..., 1]
    det = np.zeros((S, 4, S))
    det[np.arange(S)[:, None], np.arange(4)[None], s2] = 1.0
    P = (1 - slip) * det + slip * det.mean(axis=1, keepdims=True)
    R = np.zeros(S)
    R[S - 1] = 1.0
    R[[size + 1, 2 * size + 2]] = -1.0
    start = np.zeros(S)
    start[0] = 1.0
    return TabularMDP(P, R, gamma, horizon, start, name=f"grid{size}", grid_shape=(size, size))
