"""Continuous-state tasks beside the tabular MDPs: one small type and its registry.

``make_task(name, seed) -> ContinuousTask``; ``task_names()`` lists the names. A task carries what a
model-free planner and an observer need and nothing of either method: a seeded gymnasium env
factory, the private state-only reward as a vectorised function, a coverage sampler (EPIC's
distribution), a fixed state lattice (for Pearson), the horizon and the discount.

Tasks:

- ``point_rooms``: the four-rooms point mass of :mod:`.point_rooms`;
- ``point_zigzag``: the same dynamics in an S-shaped corridor. The second task is a second layout
  rather than a gymnasium control task with its reward replaced: the private reward must depend on
  the state only, and a new layout keeps the state 2-D, so the reward, the visitation and the
  observer's recovered reward can be drawn and compared on one map.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import gymnasium
import numpy as np

from . import point_rooms

__all__ = ["ContinuousTask", "make_task", "task_names"]


@dataclasses.dataclass(frozen=True)
class ContinuousTask:
    """A continuous-state task with a private state-only reward.

    name, seed: registry name and the seed of its private reward.
    make_env(reward=None, render_mode=None) -> gymnasium.Env: a fresh env (``reward`` replaces the
        private reward; seed episodes with ``env.reset(seed=...)``).
    reward(x (..., D)) -> (...): the private reward of states.
    sample_states(rng, n) -> (n, D): states from the coverage distribution (uniform on the free space).
    lattice: (M, D) fixed states (the free cells' centres of a regular grid), for Pearson.
    horizon: episode length (steps); gamma: discount; state_low, state_high: (D,) state bounds.
    """

    name: str
    seed: int
    make_env: Callable[..., gymnasium.Env]
    reward: Callable[[np.ndarray], np.ndarray]
    sample_states: Callable[[np.random.Generator, int], np.ndarray]
    lattice: np.ndarray
    horizon: int
    gamma: float
    state_low: np.ndarray
    state_high: np.ndarray

    @property
    def state_dim(self) -> int:
        return int(self.lattice.shape[1])


LATTICE_N = 25  # lattice points per axis (free ones kept)
HORIZON = 100
GAMMA = 0.99


def _point_task(name: str, layout_name: str, seed: int) -> ContinuousTask:
    walls = point_rooms.layout(layout_name)
    bumps = point_rooms.bump_parameters(walls, seed)

    def make_env(reward: Callable[[np.ndarray], np.ndarray] | None = None, render_mode: str | None = None):
        return point_rooms.PointRoomsEnv(layout_name, seed, horizon=HORIZON, reward=reward, render_mode=render_mode)

    def sample_states(rng: np.random.Generator, n: int) -> np.ndarray:
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng: {type(rng).__name__} is not allowed; expected a numpy.random.Generator")
        out = np.empty((0, 2))
        while len(out) < n:  # rejection sampling: about 2% of the square lies within a wall's margin
            x = rng.uniform(0.0, 1.0, size=(2 * n, 2))
            out = np.concatenate([out, x[point_rooms.free_mask(walls, x, 1e-3)]])
        return out[:n]

    g = (np.arange(LATTICE_N) + 0.5) / LATTICE_N
    grid = np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)
    lattice = grid[point_rooms.free_mask(walls, grid, 1e-3)]
    return ContinuousTask(name, int(seed), make_env, bumps, sample_states, lattice, HORIZON, GAMMA,
                          np.zeros(2), np.ones(2))


_TASKS: dict[str, Callable[[int], ContinuousTask]] = {
    "point_rooms": lambda seed: _point_task("point_rooms", "four_rooms", seed),
    "point_zigzag": lambda seed: _point_task("point_zigzag", "zigzag", seed),
}


def task_names() -> list[str]:
    """Every name :func:`make_task` accepts."""
    return list(_TASKS)


def make_task(name: str, seed: int) -> ContinuousTask:
    """Build continuous task ``name`` with the private reward of ``seed``."""
    if name not in _TASKS:
        raise ValueError(f"task name: {name!r} is unknown; known: {', '.join(task_names())}")
    if isinstance(seed, bool) or int(seed) != seed or int(seed) < 0:
        raise ValueError(f"seed: {seed!r} is not allowed; expected an int >= 0")
    return _TASKS[name](int(seed))
