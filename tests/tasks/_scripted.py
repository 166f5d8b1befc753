"""A scripted demonstrator for the continuous tasks: the shortest lattice path to the best bump.

Test and benchmark support only (not a planner): a breadth-first search over a fine grid of the
free space (edges the env's walls do not block) gives each cell its distance to the goal cell (the
lattice point of the highest true reward); the policy steps towards the neighbouring cell closer to
the goal, then towards the goal itself, with unit-norm actions.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from reward_privacy.envs import point_rooms

GRID = 50  # cells per axis


def goal_seeking_policy(task, goal=None):
    """``act(obs) -> action`` moving along shortest grid paths to ``goal`` (default: the lattice argmax)."""
    env = task.make_env()
    walls = env.unwrapped.walls
    env.close()
    goal = task.lattice[int(np.argmax(task.reward(task.lattice)))] if goal is None else np.asarray(goal, float)
    c = (np.arange(GRID) + 0.5) / GRID
    centres = np.stack(np.meshgrid(c, c, indexing="ij"), axis=-1)
    free = point_rooms.free_mask(walls, centres, 0.5 / GRID)
    nbrs = [(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0)]
    g = tuple(np.clip((goal * GRID).astype(int), 0, GRID - 1))
    dist = np.full((GRID, GRID), np.inf)
    dist[g] = 0.0
    q = deque([g])
    while q:
        i, j = q.popleft()
        for di, dj in nbrs:
            k, l = i + di, j + dj
            if 0 <= k < GRID and 0 <= l < GRID and free[k, l] and dist[k, l] == np.inf:
                if not point_rooms.blocked(walls, centres[i, j], centres[k, l]):
                    dist[k, l] = dist[i, j] + 1.0
                    q.append((k, l))

    def move(x, target):
        d = target - x
        n = np.linalg.norm(d)
        return d / max(n, 1e-12) * min(1.0, n / point_rooms.STEP)

    def act(obs):
        x = np.asarray(obs, dtype=np.float64)
        i, j = np.clip((x * GRID).astype(int), 0, GRID - 1)
        if dist[i, j] <= 1.0 or not np.isfinite(dist[i, j]):
            return move(x, goal).astype(np.float32)
        cands = sorted((dist[i + di, j + dj], (i + di, j + dj)) for di, dj in nbrs
                       if 0 <= i + di < GRID and 0 <= j + dj < GRID)
        for _, cell in cands:  # the closest-to-goal neighbour reachable in a straight move from x
            a = move(x, centres[cell])
            if not point_rooms.blocked(walls, x, x + point_rooms.STEP * a):
                return a.astype(np.float32)
        return move(x, centres[i, j]).astype(np.float32)

    return act
