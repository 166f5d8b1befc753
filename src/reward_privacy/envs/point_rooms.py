"""Continuous-state tasks: a 2-D point mass among walls, with a seeded state-only private reward.

The arena is the unit square. The state is the position ``x = (x0, x1)`` in ``[0, 1]^2``; the action
``a`` in ``[-1, 1]^2`` moves it by ``STEP * a`` plus Gaussian noise of standard deviation ``NOISE``
per axis (from gymnasium's ``self.np_random``), clipped to the arena. A move whose segment would
touch a wall is rejected (the point stays where it was); walls are axis-aligned segments, and a door
is a gap between two of them. The reward of a step is that of the pre-step state (the tabular
convention of :class:`reward_privacy.gym.TabularEnv`); episodes are cut at the horizon
(``truncated``, never ``terminated``).

Layouts:

- ``four_rooms``: walls along ``x0 = 0.5`` and ``x1 = 0.5`` with one door in each of the four wall
  arms (the four-rooms map of the tabular tasks, made continuous); start in the lower-left room.
- ``zigzag``: two horizontal walls at ``x1 = 1/3`` and ``x1 = 2/3``, open at alternate ends, so the
  free space is one S-shaped corridor; start at the bottom left. A second topology under the same
  dynamics: what the reward's bumps reveal depends on how the walls force the paths.

The private reward is a sum of ``N_BUMPS`` Gaussian bumps ``sum_k h_k exp(-|x - c_k|^2 / (2 w_k^2))``
with distinct heights ``h_k``; centres, heights and widths come from ``numpy.random.default_rng(seed)``
(:func:`bump_parameters`), so the same seed gives the same task.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

__all__ = ["LAYOUTS", "Bumps", "PointRoomsEnv", "Walls", "bump_parameters", "free_mask", "layout"]

STEP = 0.05  # displacement per unit action (arena widths per step)
NOISE = 0.005  # standard deviation of the per-axis displacement noise
N_BUMPS = 4
WALL_CLEARANCE = 0.04  # bump centres and start states keep this distance from every wall
DOOR = 0.12  # door width


@dataclasses.dataclass(frozen=True)
class Walls:
    """Axis-aligned wall segments: ``vertical[k] = (x0, lo, hi)`` is the segment ``x0 = c, x1 in
    [lo, hi]``; ``horizontal[k] = (x1, lo, hi)`` the segment ``x1 = c, x0 in [lo, hi]``; ``start_box
    = (x0_lo, x0_hi, x1_lo, x1_hi)`` the region the start state is drawn from, uniformly."""

    vertical: np.ndarray
    horizontal: np.ndarray
    start_box: tuple[float, float, float, float]


def _gap(c: float, lo: float, hi: float, door_lo: float, door_hi: float) -> list[tuple[float, float, float]]:
    """The wall ``c, [lo, hi]`` with the door ``[door_lo, door_hi]`` cut out (two segments)."""
    return [(c, lo, door_lo), (c, door_hi, hi)]


def layout(name: str) -> Walls:
    """The walls of layout ``name`` (one of :data:`LAYOUTS`)."""
    if name == "four_rooms":
        d = DOOR
        vertical = _gap(0.5, 0.0, 0.5, 0.2, 0.2 + d) + _gap(0.5, 0.5, 1.0, 0.7, 0.7 + d)
        horizontal = _gap(0.5, 0.0, 0.5, 0.25, 0.25 + d) + _gap(0.5, 0.5, 1.0, 0.65, 0.65 + d)
        return Walls(np.array(vertical), np.array(horizontal), (0.05, 0.15, 0.05, 0.15))
    if name == "zigzag":
        horizontal = [(1.0 / 3.0, 0.0, 1.0 - 2 * DOOR), (2.0 / 3.0, 2 * DOOR, 1.0)]
        return Walls(np.zeros((0, 3)), np.array(horizontal), (0.05, 0.15, 0.05, 0.15))
    raise ValueError(f"layout: {name!r} is unknown; expected one of {LAYOUTS}")


LAYOUTS = ("four_rooms", "zigzag")


def wall_distance(walls: Walls, x: np.ndarray) -> np.ndarray:
    """Distance (..., ) from points ``x`` (..., 2) to the nearest wall segment (inf without walls)."""
    x = np.asarray(x, dtype=np.float64)
    out = np.full(x.shape[:-1], np.inf)
    for axis, segs in ((0, walls.vertical), (1, walls.horizontal)):
        for c, lo, hi in segs:
            along = np.clip(x[..., 1 - axis], lo, hi)  # nearest point of the segment, along it
            out = np.minimum(out, np.hypot(x[..., axis] - c, x[..., 1 - axis] - along))
    return out


def free_mask(walls: Walls, x: np.ndarray, clearance: float = 0.0) -> np.ndarray:
    """(...,) bool: the points ``x`` (..., 2) that lie farther than ``clearance`` from every wall."""
    return wall_distance(walls, x) > clearance


def blocked(walls: Walls, p: np.ndarray, q: np.ndarray) -> bool:
    """Whether the move from ``p`` to ``q`` (both (2,)) touches a wall: the segment ``(p, q]``
    meets a wall segment (a move that ends on a wall is blocked; one that starts on a door's line
    is not)."""
    for axis, segs in ((0, walls.vertical), (1, walls.horizontal)):
        dp = q[axis] - p[axis]
        if dp == 0.0:
            continue
        for c, lo, hi in segs:
            t = (c - p[axis]) / dp
            if 0.0 < t <= 1.0:
                along = p[1 - axis] + t * (q[1 - axis] - p[1 - axis])
                if lo <= along <= hi:
                    return True
    return False


@dataclasses.dataclass(frozen=True)
class Bumps:
    """The private reward's bumps: centres (K, 2), heights (K,), widths (K,)."""

    centres: np.ndarray
    heights: np.ndarray
    widths: np.ndarray

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """``r(x) = sum_k h_k exp(-|x - c_k|^2 / (2 w_k^2))`` for states ``x`` (..., 2) -> (...)."""
        x = np.asarray(x, dtype=np.float64)
        d2 = ((x[..., None, :] - self.centres) ** 2).sum(axis=-1)  # (..., K)
        return (self.heights * np.exp(-d2 / (2.0 * self.widths**2))).sum(axis=-1)


def bump_parameters(walls: Walls, seed: int, n_bumps: int = N_BUMPS) -> Bumps:
    """Seeded bumps: centres uniform over the free space (rejection sampling, clear of walls and the
    start box), heights a shuffled ``linspace(0.25, 1, K)`` (distinct), widths uniform in [0.05, 0.12]."""
    if isinstance(seed, bool) or int(seed) != seed or int(seed) < 0:
        raise ValueError(f"seed: {seed!r} is not allowed; expected an int >= 0")
    rng = np.random.default_rng(int(seed))
    lo0, hi0, lo1, hi1 = walls.start_box
    centres: list[np.ndarray] = []
    while len(centres) < n_bumps:
        c = rng.uniform(0.05, 0.95, size=2)
        in_start = lo0 - 0.1 <= c[0] <= hi0 + 0.1 and lo1 - 0.1 <= c[1] <= hi1 + 0.1
        if free_mask(walls, c, WALL_CLEARANCE) and not in_start:
            centres.append(c)
    heights = rng.permutation(np.linspace(0.25, 1.0, n_bumps))
    widths = rng.uniform(0.05, 0.12, size=n_bumps)
    return Bumps(np.array(centres), heights, widths)


class PointRoomsEnv(gymnasium.Env):
    """The point mass of the module docstring as a gymnasium environment.

    Args:
        layout_name: one of :data:`LAYOUTS`.
        reward_seed: seeds the private reward's bumps (:func:`bump_parameters`).
        horizon: episode length (steps).
        reward: optional reward ``f(x (..., 2)) -> (...)`` replacing the bumps (e.g. an anti-reward or
            an observer's recovered reward), evaluated on the pre-step state.
        render_mode: None or "rgb_array" (a ``RENDER_SIZE`` square RGB frame).
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 20}
    RENDER_SIZE = 128

    def __init__(
        self,
        layout_name: str = "four_rooms",
        reward_seed: int = 0,
        *,
        horizon: int = 100,
        reward: Any | None = None,
        render_mode: str | None = None,
    ) -> None:
        super().__init__()
        if isinstance(horizon, bool) or int(horizon) != horizon or int(horizon) < 1:
            raise ValueError(f"horizon: {horizon!r} is not allowed; expected an int >= 1")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r} is not allowed; expected None or 'rgb_array'")
        self.walls = layout(layout_name)
        self.bumps = bump_parameters(self.walls, reward_seed)
        self.reward_fn = self.bumps if reward is None else reward
        self.horizon = int(horizon)
        self.render_mode = render_mode
        self.observation_space = spaces.Box(0.0, 1.0, shape=(2,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self._x = np.zeros(2)
        self._t = 0

    def _obs(self) -> np.ndarray:
        return np.clip(self._x, 0.0, 1.0).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        lo0, hi0, lo1, hi1 = self.walls.start_box
        self._x = np.array([self.np_random.uniform(lo0, hi0), self.np_random.uniform(lo1, hi1)])
        self._t = 0
        return self._obs(), {"t": 0}

    def step(self, action):
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(2), -1.0, 1.0)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action: {action!r} is not allowed; expected 2 finite numbers")
        r = float(self.reward_fn(self._x))  # the pre-step state's reward
        q = np.clip(self._x + STEP * a + self.np_random.normal(0.0, NOISE, size=2), 0.0, 1.0)
        if not blocked(self.walls, self._x, q):
            self._x = q
        self._t += 1
        return self._obs(), r, False, self._t >= self.horizon, {"t": self._t}

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        n = self.RENDER_SIZE
        g = (np.arange(n) + 0.5) / n
        xx = np.stack(np.meshgrid(g, g[::-1], indexing="xy"), axis=-1)  # row 0 is the top (x1 = 1)
        v = self.bumps(xx)
        v = v / max(float(v.max()), 1e-12)
        img = np.stack([255 - 120 * v, 255 - 60 * v, np.full_like(v, 255.0)], axis=-1)
        img[~free_mask(self.walls, xx, 1.0 / n)] = 0.0
        i, j = int((1.0 - self._x[1]) * (n - 1)), int(self._x[0] * (n - 1))
        img[max(i - 2, 0):i + 3, max(j - 2, 0):j + 3] = (220.0, 30.0, 30.0)
        return img.astype(np.uint8)
