"""Minigrid's Four Rooms as a tabular MDP, and a Minigrid-tile renderer for any Four Rooms MDP.

The paper names Minigrid's ``FourRoomsEnv`` (19 x 19 cells with outer walls, four doors placed by the
environment's seeded generator); the authors' code used its own grid (:mod:`.four_rooms`). This
module offers the Minigrid layout with the authors' dynamics and rewards:

- layout: ``FourRoomsEnv().reset(seed=seed)``, then the wall cells are read from
  ``env.unwrapped.grid`` (its ``encode()`` object-type channel). Positions only: the agent's heading,
  the goal square and Minigrid's turn/forward actions are not modelled;
- states: all 19 x 19 cells, state id = y * 19 + x (row y, column x), wall cells included;
- moves (0 up, 1 right, 2 down, 3 left): intended 0.7, each perpendicular 0.15, blocked moves stay
  (the authors' ``FourRooms`` slip);
- rewards: the authors' scheme on the same seed (:func:`.four_rooms.room_rewards`): four room means
  from ``arange(-1, 1, 0.1)`` without replacement (top-left, top-right, bottom-left, bottom-right),
  cells ``normal(mean, 0.3)`` in row-major order, walls and door cells 0;
- start uniform over free cells (doors included); gamma 0.99, H 500 (as ``four_rooms``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..mdp import TabularMDP
from ._common import check_int
from .four_rooms import grid_mdp, room_index, room_rewards

__all__ = ["MINIGRID_SIZE", "MinigridLayout", "four_rooms_minigrid", "minigrid_env", "render_four_rooms"]

MINIGRID_SIZE = 19  # FourRoomsEnv's fixed grid size


@dataclasses.dataclass(frozen=True)
class MinigridLayout:
    """What the Minigrid environment placed for a seed (cells as (row y, column x)).

    Attributes:
        wall: (19, 19) bool, True on wall cells.
        goal: (row, col) of the goal square (not modelled by the MDP).
        agent: (row, col) of the agent's start (the MDP starts uniformly instead).
        room_means: the four room means of the reward draw.
    """

    wall: np.ndarray
    goal: tuple[int, int]
    agent: tuple[int, int]
    room_means: np.ndarray


def minigrid_env(seed: int):  # -> minigrid FourRoomsEnv, reset with the seed
    """Minigrid's ``FourRoomsEnv`` after ``reset(seed=seed)``."""
    from minigrid.envs import FourRoomsEnv

    env = FourRoomsEnv()
    env.reset(seed=int(seed))
    return env


def _layout(seed: int) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    from minigrid.core.constants import OBJECT_TO_IDX

    env = minigrid_env(seed)
    grid = env.unwrapped.grid
    obj_type = grid.encode()[:, :, 0].T  # encode() is (width x, height y, 3) -> (y, x)
    wall = obj_type == OBJECT_TO_IDX["wall"]
    gy, gx = np.argwhere(obj_type == OBJECT_TO_IDX["goal"])[0]
    ax, ay = env.unwrapped.agent_pos
    return wall, (int(gy), int(gx)), (int(ay), int(ax))


def four_rooms_minigrid(seed: int, *, return_layout: bool = False) -> TabularMDP | tuple[TabularMDP, MinigridLayout]:
    """The tabular Four Rooms on Minigrid's layout for ``seed``.

    Returns a TabularMDP with P (361, 4, 361), state reward (361,), start uniform over free cells,
    gamma 0.99, horizon 500, grid_shape (19, 19); with ``return_layout`` also the layout.
    """
    seed = check_int("seed", seed, range(0, 2**32))
    wall, goal, agent = _layout(seed)
    c = MINIGRID_SIZE // 2
    R, means = room_rewards(seed, room_index(wall, c, c))
    n = MINIGRID_SIZE
    mdp = grid_mdp(wall, R, f"four_rooms_minigrid_{n}x{n}-seed{seed}")
    if return_layout:
        return mdp, MinigridLayout(wall, goal, agent, means)
    return mdp


def render_four_rooms(
    mdp: TabularMDP,
    heat: np.ndarray | None = None,
    *,
    walls: np.ndarray | None = None,
    tile_size: int = 32,
    cmap: str = "magma",
    alpha: float = 0.8,
    vmin: float | None = None,
    vmax: float | None = None,
    frame: bool | None = None,
) -> np.ndarray:
    """Draw a grid MDP with Minigrid's tiles, optionally with a heat map of a state quantity.

    Args:
        mdp: a grid MDP (``grid_shape`` set), e.g. ``four_rooms`` or ``four_rooms_minigrid``.
        heat: optional (S,) state quantity (occupancy, reward, ...) drawn over the free cells with
            ``cmap``, normalised to [vmin, vmax] (default: its min and max over free cells).
        walls: (S,) or grid-shaped bool wall mask; default: the cells with zero start probability
            (the wall cells of both Four Rooms generators).
        tile_size: pixels per cell.
        alpha: opacity of the heat colour over a tile.
        frame: add a one-cell outer wall (Minigrid style); default: only when the border has free
            cells (the authors' grid has no outer wall).

    Returns:
        RGB image, uint8, shape (rows_px, cols_px, 3) with rows_px = (rows + 2 frame) * tile_size.
    """
    from minigrid.core.grid import Grid
    from minigrid.core.world_object import Wall

    if mdp.grid_shape is None:
        raise ValueError(f"mdp: {mdp.name!r} has grid_shape None; render_four_rooms needs a grid MDP")
    rows, cols = mdp.grid_shape
    wall = (mdp.start == 0) if walls is None else np.asarray(walls, dtype=bool)
    if wall.size != rows * cols:
        raise ValueError(f"walls: {wall.size} cells given; expected {rows * cols} (grid {rows}x{cols})")
    wall = wall.reshape(rows, cols)
    ts = check_int("tile_size", tile_size, range(4, 257))
    if not 0.0 <= alpha <= 1.0:
        raise ValueError(f"alpha: {alpha!r} is outside the allowed range [0, 1]")
    border = np.concatenate([wall[0], wall[-1], wall[:, 0], wall[:, -1]])
    pad = int(not border.all()) if frame is None else int(bool(frame))
    full = np.pad(wall, pad, constant_values=True)
    grid = Grid(cols + 2 * pad, rows + 2 * pad)
    for y, x in np.argwhere(full):  # placing Minigrid's wall objects
        grid.set(int(x), int(y), Wall())
    img = grid.render(ts, agent_pos=(-1, -1)).astype(np.float64)  # (H px, W px, 3)

    if heat is not None:
        import matplotlib

        h = np.asarray(heat, dtype=np.float64).ravel()
        if h.shape != (rows * cols,) or not np.all(np.isfinite(h)):
            raise ValueError(f"heat: shape {np.shape(heat)} (finite values needed); expected ({rows * cols},)")
        free = ~wall.ravel()
        lo = h[free].min() if vmin is None else float(vmin)
        hi = h[free].max() if vmax is None else float(vmax)
        z = np.clip((h - lo) / (hi - lo), 0.0, 1.0) if hi > lo else np.full_like(h, 0.5)
        colour = matplotlib.colormaps[cmap](z)[:, :3] * 255.0  # (S, 3)
        tiles = img.reshape(rows + 2 * pad, ts, cols + 2 * pad, ts, 3)
        inner = tiles[pad : pad + rows, :, pad : pad + cols]  # (rows, ts, cols, ts, 3) view
        c = colour.reshape(rows, 1, cols, 1, 3)
        m = free.reshape(rows, 1, cols, 1, 1)
        inner[...] = np.where(m, (1 - alpha) * inner + alpha * c, inner)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)
