"""Shared pieces of the environment generators: argument checks and grid slip dynamics."""

from __future__ import annotations

import numpy as np

__all__ = ["ACTION_DELTAS", "check_int", "grid_slip_transitions"]

# The authors' grid action order (FourRooms): 0 up, 1 right, 2 down, 3 left, as (d_row, d_col).
ACTION_DELTAS = np.array([[-1, 0], [0, 1], [1, 0], [0, -1]], dtype=np.int64)
# The two perpendicular slips of each action, in the order the authors add them:
# up/down slip left then right; right/left slip up then down.
_PERPENDICULAR = np.array([[3, 1], [0, 2], [3, 1], [0, 2]], dtype=np.int64)


def check_int(field: str, value: object, allowed: range | tuple[int, ...]) -> int:
    """``value`` as an int if it lies in ``allowed``, else a ValueError naming the field."""
    shown = f"{allowed.start}..{allowed.stop - 1}" if isinstance(allowed, range) else str(allowed)
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        try:
            ok = float(value) == int(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ValueError(f"{field}: {value!r} is not an integer; allowed: {shown}")
    v = int(value)  # type: ignore[arg-type]
    if v not in allowed:
        raise ValueError(f"{field}: {v!r} is out of range; allowed: {shown}")
    return v


def grid_slip_transitions(wall: np.ndarray, noise: float = 0.3) -> np.ndarray:
    """Slippery compass moves on a grid whose ``wall`` cells block movement.

    Args:
        wall: (rows, cols) bool, True where a cell is a wall. State id = i * cols + j; wall cells are
            states too (unreachable from free cells).
        noise: slip probability; the intended move happens with 1 - noise and each perpendicular move
            with noise / 2. A move off the grid or into a wall leaves the agent in place.

    Returns:
        P[s, a, s2], shape (S, 4, S), accumulated in the authors' order (intended, then the two
        slips), so coinciding destinations sum exactly as theirs.
    """
    wall = np.asarray(wall, dtype=bool)
    rows, cols = wall.shape
    S = rows * cols
    ij = np.stack(np.unravel_index(np.arange(S), (rows, cols)), axis=1)  # (S, 2)
    nxt = ij[:, None, :] + ACTION_DELTAS[None, :, :]  # (S, 4 directions, 2)
    nxt[..., 0] = np.clip(nxt[..., 0], 0, rows - 1)
    nxt[..., 1] = np.clip(nxt[..., 1], 0, cols - 1)
    blocked = wall[nxt[..., 0], nxt[..., 1]]
    dest = np.where(blocked, np.arange(S)[:, None], nxt[..., 0] * cols + nxt[..., 1])  # dest[s, d]
    P = np.zeros((S, 4, S))
    s_idx = np.repeat(np.arange(S), 4)
    a_idx = np.tile(np.arange(4), S)
    np.add.at(P, (s_idx, a_idx, dest.ravel()), 1.0 - noise)
    for k in range(2):  # the two slips, in order
        np.add.at(P, (s_idx, a_idx, dest[:, _PERPENDICULAR[:, k]].ravel()), noise / 2)
    return P
