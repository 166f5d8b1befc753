"""Random MDPs: the authors' ``RandomMDP`` (``original_code.md`` section 1.1), seed-faithful.

Inside ``temporary_seed(seed)`` (on a local legacy stream, see :mod:`._seeding`):

1. ``S = randint(28, 41)`` then ``A = randint(2, 16)``, each only when not given;
2. pymdptoolbox 4.0b3 ``example.rand(S, A)`` (dense): for each action ``a``, then each state ``s``:
   ``m = U^S``, ``thr = U``, ``mask = m > thr``; if the mask is empty ``mask[randint(0, S)] = 1``;
   ``P[a, s] = mask * U^S`` row-normalised; then ``mask * (2 U^S - 1)``, the library's own reward,
   discarded here but drawn because it consumes the stream;
3. ``R[s] = 2 U - 1`` for ``s = 0..S-1``;
4. start at state 0, gamma 0.9, H 100.
"""

from __future__ import annotations

import numpy as np

from ..mdp import TabularMDP
from ._common import check_int
from ._seeding import LegacyStream

__all__ = ["GAMMA", "HORIZON", "mdptoolbox_rand_transitions", "random_mdp"]

GAMMA = 0.9
HORIZON = 100
_SIZE_LIMIT = range(2, 1001)  # pymdptoolbox needs S, A > 1


def mdptoolbox_rand_transitions(rs: np.random.RandomState, n_states: int, n_actions: int) -> np.ndarray:
    """pymdptoolbox's dense ``example.rand`` transition draw on ``rs``; returns P[a, s, s2] (A, S, S).

    The row-by-row loop is the draw order itself: a conditional ``randint`` for an empty mask sits
    between one row's draws, so the stream cannot be drawn in one block.
    """
    S, A = n_states, n_actions
    P = np.zeros((A, S, S))
    for a in range(A):
        for s in range(S):
            m = rs.random_sample(S)
            thr = rs.random_sample()
            mask = (m > thr).astype(np.float64)
            if mask.sum() == 0:
                mask[rs.randint(0, S)] = 1.0
            row = mask * rs.random_sample(S)
            P[a, s] = row / row.sum()
            rs.random_sample(S)  # the library's reward draw: 2 U^S - 1, discarded
    return P


def random_mdp(seed: int, n_states: int | None = None, n_actions: int | None = None) -> TabularMDP:
    """The authors' random MDP for ``seed``; S in 28..40 and A in 2..15 unless given.

    Returns a TabularMDP with P (S, A, S), state reward (S,) in [-1, 1), start one-hot at state 0,
    gamma 0.9, horizon 100.
    """
    seed = check_int("seed", seed, range(0, 2**32))
    if n_states is not None:
        n_states = check_int("n_states", n_states, _SIZE_LIMIT)
    if n_actions is not None:
        n_actions = check_int("n_actions", n_actions, _SIZE_LIMIT)
    stream = LegacyStream()
    with stream.temporary_seed(seed) as rs:
        S = int(rs.randint(28, 41)) if n_states is None else n_states
        A = int(rs.randint(2, 16)) if n_actions is None else n_actions
        P_ass = mdptoolbox_rand_transitions(rs, S, A)
        R = 2 * rs.random_sample(S) - 1
    start = np.zeros(S)
    start[0] = 1.0
    sizes = "" if n_states is None and n_actions is None else f"_{S}x{A}"
    return TabularMDP(
        P=np.ascontiguousarray(np.swapaxes(P_ass, 0, 1)),
        reward=R,
        gamma=GAMMA,
        horizon=HORIZON,
        start=start,
        name=f"random_mdp{sizes}-seed{seed}",
    )
