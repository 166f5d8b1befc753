"""Four Rooms: the authors' own grid (``original_code.md`` section 1.2), seed-faithful.

- Grid (2m+1) x (2m+1) for room size m (9x9 for m = 4, 13x13 for m = 6), state id = i * (2m+1) + j,
  wall cells included as states. Row m and column m are walls; no outer walls (borders clip).
- Doors: column m is opened at rows ``vd = [choice(0..m-1, n, no-replace), choice(m+1..2m, n)]`` and
  row m at columns ``hd`` likewise; the four choices are made under ``temporary_seed(seed)``,
  ``seed + 1``, ``seed + 2``, ``seed + 3`` (each its own, not nested). Default n = m // 2
  (discrete_eval); ``n_doors="random"`` is dp_eval's ``randint(1, m)`` under ``temporary_seed(seed)``.
- Moves (0 up, 1 right, 2 down, 3 left): intended 0.7, each perpendicular 0.15; into a wall or off the
  grid stays.
- Rewards: under ``temporary_seed(seed)`` a *nested* ``temporary_seed(seed)`` draws the four room
  means without replacement from ``np.arange(-1, 1, 0.1)`` (top-left, top-right, bottom-left,
  bottom-right); on exit the stream is reseeded with the backup ``b`` the nested block drew from
  ``RandomState(seed)``, and each room cell, in row-major order, gets ``normal(mean, 0.3)`` from it.
  Wall and door cells get 0 and draw nothing.
- Start uniform over non-wall cells (doors included); gamma 0.99, H 500.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..mdp import TabularMDP
from ._common import check_int, grid_slip_transitions
from ._seeding import LegacyStream

__all__ = [
    "GAMMA",
    "HORIZON",
    "PAPER_ROOM_SIZES",
    "ROOM_SIZES",
    "FourRoomsLayout",
    "four_rooms",
    "four_rooms_layout",
    "resolve_n_doors",
    "room_index",
    "room_rewards",
]

GAMMA = 0.99
HORIZON = 500
NOISE = 0.3
R_LOW, R_HIGH, R_STD = -1, 1, 0.3
PAPER_ROOM_SIZES = (4, 6)
ROOM_SIZES = range(2, 11)

@dataclasses.dataclass(frozen=True)
class FourRoomsLayout:
    """The walls and doors of an authors' Four Rooms grid.

    Attributes:
        wall: (2m+1, 2m+1) bool, True on wall cells.
        vertical_doors: rows where column m is open, in draw order (n per half).
        horizontal_doors: columns where row m is open, in draw order.
        room_means: the four room means (top-left, top-right, bottom-left, bottom-right).
    """

    wall: np.ndarray
    vertical_doors: np.ndarray
    horizontal_doors: np.ndarray
    room_means: np.ndarray


def _choice_without_replacement(stream: LegacyStream, seed: int, low: float, high: float, n: int,
                                step: float = 1) -> np.ndarray:
    """The authors' ``_random_without_replacement``: ``choice(arange(low, high, step), n)`` seeded."""
    with stream.temporary_seed(seed) as rs:
        return rs.choice(np.arange(low, high, step=step), size=n, replace=False)


def resolve_n_doors(seed: int, room_size: int, n_doors: int | str | None) -> int:
    """``None`` -> m // 2; ``"random"`` -> dp_eval's ``randint(1, m)`` under temporary_seed(seed)."""
    if n_doors is None:
        return room_size // 2
    if isinstance(n_doors, str):
        if n_doors != "random":
            raise ValueError(f"n_doors: {n_doors!r} is not allowed; expected an int 1..{room_size}, None or 'random'")
        with LegacyStream().temporary_seed(seed) as rs:
            return int(rs.randint(1, room_size))
    return check_int("n_doors", n_doors, range(1, room_size + 1))


def room_rewards(seed: int, room: np.ndarray, r_low: float = R_LOW, r_high: float = R_HIGH,
                 r_std: float = R_STD) -> tuple[np.ndarray, np.ndarray]:
    """The authors' room reward draw.

    Args:
        seed: the environment seed.
        room: (rows, cols) int, the room index 0..3 of each cell, -1 for walls and doors.

    Returns:
        (R (rows * cols,), room_means (4,)).
    """
    stream = LegacyStream()
    room = np.asarray(room).ravel()
    R = np.zeros(room.size)
    with stream.temporary_seed(seed):
        means = _choice_without_replacement(stream, seed, r_low, r_high, 4, step=0.1)
        cells = np.flatnonzero(room >= 0)  # row-major
        R[cells] = stream.rs.normal(means[room[cells]], r_std)
    return R, means


def four_rooms_layout(seed: int, room_size: int, n_doors: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(wall (2m+1, 2m+1) bool, vertical doors, horizontal doors) for the authors' grid."""
    m = room_size
    stream = LegacyStream()
    vd = np.concatenate([_choice_without_replacement(stream, seed, 0, m, n_doors),
                         _choice_without_replacement(stream, seed + 1, m + 1, 2 * m + 1, n_doors)])
    hd = np.concatenate([_choice_without_replacement(stream, seed + 2, 0, m, n_doors),
                         _choice_without_replacement(stream, seed + 3, m + 1, 2 * m + 1, n_doors)])
    wall = np.zeros((2 * m + 1, 2 * m + 1), dtype=bool)
    wall[m, :] = True
    wall[:, m] = True
    wall[m, hd] = False
    wall[vd, m] = False
    return wall, vd.astype(np.int64), hd.astype(np.int64)


def room_index(wall: np.ndarray, centre_row: int, centre_col: int) -> np.ndarray:
    """(rows, cols) room index: 0 top-left, 1 top-right, 2 bottom-left, 3 bottom-right, -1 otherwise.

    A cell belongs to a room when it is not a wall and lies off the dividing row and column.
    """
    rows, cols = wall.shape
    i, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    room = 2 * (i > centre_row) + (j > centre_col)
    off_lines = (i != centre_row) & (j != centre_col) & ~wall
    return np.where(off_lines, room, -1)


def four_rooms(seed: int, room_size: int = 4, n_doors: int | str | None = None,
               *, return_layout: bool = False) -> TabularMDP | tuple[TabularMDP, FourRoomsLayout]:
    """The authors' Four Rooms for ``seed``; (2 room_size + 1)^2 grid cells as states.

    Returns a TabularMDP with P (S, 4, S), state reward (S,), start uniform over free cells,
    gamma 0.99, horizon 500, grid_shape (2m+1, 2m+1); with ``return_layout`` also the layout.
    """
    seed = check_int("seed", seed, range(0, 2**32 - 3))
    m = check_int("room_size", room_size, ROOM_SIZES)
    n = resolve_n_doors(seed, m, n_doors)
    wall, vd, hd = four_rooms_layout(seed, m, n)
    R, means = room_rewards(seed, room_index(wall, m, m))
    g = 2 * m + 1
    doors = "" if n_doors is None else f"_doors{n}"
    mdp = grid_mdp(wall, R, f"four_rooms_{g}x{g}{doors}-seed{seed}")
    if return_layout:
        return mdp, FourRoomsLayout(wall, vd, hd, means)
    return mdp


def grid_mdp(wall: np.ndarray, reward: np.ndarray, name: str) -> TabularMDP:
    """A Four Rooms MDP on the (n, n) layout ``wall``: 0.7 / 0.15 / 0.15 slip moves, start uniform over
    the free cells, gamma 0.99, H 500 (shared by the authors' grid and Minigrid's)."""
    start = (~wall).ravel().astype(np.float64)
    start /= start.sum()
    return TabularMDP(P=grid_slip_transitions(wall, NOISE), reward=reward, gamma=GAMMA, horizon=HORIZON,
                      start=start, name=name, grid_shape=wall.shape)
