"""Test-side references: the spec's generator procedures written out literally on numpy's GLOBAL
legacy stream with scalar draws (original_code.md Part 2, sections 0.4 and 1), for cross-checking the
library's local-RandomState, vectorised versions. Use inside ``global_numpy_state_kept()``.
"""

from __future__ import annotations

import contextlib

import numpy as np


@contextlib.contextmanager
def global_numpy_state_kept():
    """Run a block that draws from the global stream, then put the global state back."""
    state = np.random.get_state()
    try:
        yield
    finally:
        np.random.set_state(state)


@contextlib.contextmanager
def temporary_seed(seed):
    """The spec's helper: backup from the current global stream, reseed, reseed with backup on exit."""
    backup = np.random.randint(2**32 - 1, dtype=np.uint32)
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.seed(backup)


def random_mdp(seed, s_size=None, a_size=None):
    """(P (A, S, S), R (S,)) by the spec's section 1.1 draw order, one scalar/row draw at a time."""
    with temporary_seed(seed):
        if s_size is None:
            s_size = np.random.randint(28, 41)
        if a_size is None:
            a_size = np.random.randint(2, 16)
        S, A = s_size, a_size
        P = np.zeros((A, S, S))
        for a in range(A):
            for s in range(S):
                m = np.random.random(S)
                r = np.random.random()
                m[m <= r] = 0
                m[m > r] = 1
                if m.sum() == 0:
                    m[np.random.randint(0, S)] = 1
                P[a][s] = m * np.random.random(S)
                P[a][s] = P[a][s] / P[a][s].sum()
                _ = m * (2 * np.random.random(S) - np.ones(S, dtype=int))
        R = np.zeros(S)
        for s in range(S):
            R[s] = 2 * np.random.random() - 1
    return P, R


def frozen_lake_rewards(seed, desc):
    g = len(desc)
    R = np.zeros(g * g)
    with temporary_seed(seed):
        for i in range(g):
            for j in range(g):
                R[i * g + j] = -1 if desc[i][j] == "H" else np.random.rand()
    return R


def _choice(seed, low, high, n, step=1):
    with temporary_seed(seed):
        return np.random.choice(np.arange(low, high, step=step), size=n, replace=False)


def four_rooms_rewards(seed, wall, m):
    """R (S,) and room means: nested temporary_seed for the means, then scalar normals row-major."""
    g = wall.shape[0]
    R = np.zeros(g * g)
    with temporary_seed(seed):
        means = _choice(seed, -1, 1, 4, step=0.1)
        for i in range(g):
            for j in range(g):
                if wall[i, j] or i == m or j == m:
                    continue
                k = (0 if j < m else 1) if i < m else (2 if j < m else 3)
                R[i * g + j] = np.random.normal(means[k], 0.3)
    return R, means


def four_rooms_doors(seed, m, n):
    vd = np.concatenate([_choice(seed, 0, m, n), _choice(seed + 1, m + 1, 2 * m + 1, n)])
    hd = np.concatenate([_choice(seed + 2, 0, m, n), _choice(seed + 3, m + 1, 2 * m + 1, n)])
    return vd, hd


def four_rooms_step_distribution(wall, s, a, noise=0.3):
    """The exact next-state distribution of one (s, a) from the spec's rules, cell by cell."""
    g = wall.shape[0]
    i, j = divmod(s, g)
    moves = {0: (-1, 0), 1: (0, 1), 2: (1, 0), 3: (0, -1)}

    def go(d):
        di, dj = moves[d]
        ni, nj = min(max(i + di, 0), g - 1), min(max(j + dj, 0), g - 1)
        return s if wall[ni, nj] else ni * g + nj

    perp = (3, 1) if a in (0, 2) else (0, 2)
    out = np.zeros(g * g)
    out[go(a)] += 1 - noise
    out[go(perp[0])] += noise / 2
    out[go(perp[1])] += noise / 2
    return out


def cyber_mtd(data_10_25_1_3, version, noise=0.3, w=(0.8, 0.0, 0.2)):
    """(P, R) by the spec's section 1.4, with scalar draws in the code's loop order."""
    with temporary_seed(0):
        cd = data_10_25_1_3.reshape(25, 10, 3).copy()
        np.random.shuffle(cd)
        cd = cd[:25].reshape(-1, 25, 3)
        netw = cd[version]
        S, A = netw.shape[0] * 2, netw.shape[1] * 2
        P = np.ones((S, A, S)) * (noise / S)
        for s in range(S):
            for a in range(A):
                P[s, a, a] = (1 - noise) / 2
                P[s, a, a + 1 if a % 2 == 0 else a - 1] = (1 - noise) / 2
                P[s, a, np.random.randint(0, S)] += 1 - np.sum(P[s, a, :])
        R = np.zeros(S)
        F = netw / np.linalg.norm(netw, axis=0, keepdims=True)
        for s in range(0, S, 2):
            R[s + 1] = np.dot(F[s // 2], list(w))
            R[s] = np.dot(F[s // 2], list(w)) - np.random.random() / 5
    return P, R
