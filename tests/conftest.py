"""Shared fixtures: seeded generators and small random MDPs."""

from __future__ import annotations

import numpy as np
import pytest

from reward_privacy.mdp import TabularMDP


def random_tabular_mdp(
    rng: np.random.Generator,
    n_states: int = 12,
    n_actions: int = 3,
    horizon: int | None = 40,
    gamma: float = 0.9,
    density: float = 1.0,
    state_reward: bool = True,
) -> TabularMDP:
    """A random MDP with dense (or masked) rows, reward U[-1, 1), start at state 0."""
    P = rng.random((n_states, n_actions, n_states))
    if density < 1.0:
        P = P * (rng.random(P.shape) < density)
        P[..., 0] += (P.sum(-1) == 0)
    P /= P.sum(-1, keepdims=True)
    shape = (n_states,) if state_reward else (n_states, n_actions)
    start = np.zeros(n_states)
    start[0] = 1.0
    return TabularMDP(P, rng.uniform(-1, 1, shape), gamma, horizon, start, name="random-test")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(0)


@pytest.fixture
def small_mdp(rng: np.random.Generator) -> TabularMDP:
    return random_tabular_mdp(rng)
