"""Helpers for the observer tests: a MEIR policy built here by bisection on lambda with soft VI
(the planners are another module's; observers must not depend on them)."""

from __future__ import annotations

import dataclasses

import numpy as np

from reward_privacy import solvers
from reward_privacy.mdp import TabularMDP


@dataclasses.dataclass(frozen=True)
class Meir:
    lam: float
    e_min: float
    policy: np.ndarray  # (H, S, A)
    state_occupancy: np.ndarray  # (S,), t < H
    state_action_occupancy: np.ndarray


def meir(mdp: TabularMDP, fraction: float, reward: np.ndarray | None = None) -> Meir:
    """``softVI(lambda r)`` with J_r = E_hat + fraction (E* - E_hat), lambda by bisection on [0, 250]."""
    r = mdp.reward if reward is None else reward
    m = mdp if reward is None else mdp.replace(reward=reward)
    e_star, e_hat = solvers.optimal_return(m), solvers.uniform_return(m)
    e_min = e_hat + fraction * (e_star - e_hat)
    lo, hi = 0.0, 250.0
    for _ in range(60):
        lam = 0.5 * (lo + hi)
        if solvers.solve(m, r, inverse_temperature=lam).expected_return < e_min:
            lo = lam
        else:
            hi = lam
    lam = 0.5 * (lo + hi)
    sol = solvers.solve(m, r, inverse_temperature=lam)
    return Meir(lam, e_min, sol.policy, sol.state_occupancy, sol.state_action_occupancy)


def random_mdp(seed: int, n_states: int = 12, n_actions: int = 3, horizon: int = 40, gamma: float = 0.9) -> TabularMDP:
    """P[s, a, .] proportional to U(0, 1)^3 (dense, generic), start at state 0, r ~ U[-1, 1]^S."""
    rng = np.random.default_rng(seed)
    P = rng.random((n_states, n_actions, n_states)) ** 3
    P /= P.sum(-1, keepdims=True)
    start = np.zeros(n_states)
    start[0] = 1.0
    return TabularMDP(P, rng.uniform(-1, 1, n_states), gamma, horizon, start, name=f"rand{seed}")


def grid_mdp(seed: int, rows: int = 4, cols: int = 5, horizon: int = 30, gamma: float = 0.9) -> TabularMDP:
    """A noisy 4-move grid (state id = i * cols + j), uniform start, r ~ U[-1, 1]."""
    rng = np.random.default_rng(seed)
    S = rows * cols
    ij = np.stack([np.arange(S) // cols, np.arange(S) % cols], axis=1)
    moves = np.array([[-1, 0], [1, 0], [0, -1], [0, 1]])
    P = np.zeros((S, 4, S))
    for a, mv in enumerate(moves):
        nij = np.clip(ij + mv, 0, [rows - 1, cols - 1])
        P[np.arange(S), a, nij[:, 0] * cols + nij[:, 1]] += 0.8
    P += 0.2 / S
    P /= P.sum(-1, keepdims=True)
    return TabularMDP(P, rng.uniform(-1, 1, S), gamma, horizon, np.full(S, 1.0 / S), name=f"grid{seed}",
                      grid_shape=(rows, cols))
