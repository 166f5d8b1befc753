"""The learner-occupancy kernel's output is pinned bit for bit on the grid worlds.

Four Rooms' MCE-IRL fits are chaotic (one ulp in an iteration's occupancy moves the recovered reward's
|Pearson| by 0.01-0.1 after 1000 iterations), so a speed change in the kernel must not move a bit:
the hashes below are of the per-state-layout kernel that produced the committed paper tables.
"""

import hashlib

import numpy as np
import pytest

from reward_privacy import envs
from reward_privacy.observers._mce_kernel import LearnerOccupancy

PINNED = {
    ("four_rooms_9x9", 11): "5fdb162e9bb72508",
    ("four_rooms_13x13", 1): "71a770d3581f1717",
    ("frozen_lake_5x5", 3): "5346d29a178252a3",
    ("frozen_lake_10x10", 0): "68cad12abc11a87c",
}


@pytest.mark.parametrize(("env", "seed"), sorted(PINNED))
def test_kernel_output_is_bit_identical_to_the_pinned_one(env, seed):
    m = envs.make(env, seed)
    r = np.random.default_rng(seed).normal(size=(11, m.n_states)) * 2.0
    D = LearnerOccupancy(m.P, m.start, m.gamma, m.horizon)(r)
    assert hashlib.sha256(D.tobytes()).hexdigest()[:16] == PINNED[(env, seed)]


def test_each_run_is_independent_of_its_batch():
    """A run's occupancy is the same, bit for bit, alone or among 43 others (no cross-run sums)."""
    m = envs.make("four_rooms_9x9", 15)
    k = LearnerOccupancy(m.P, m.start, m.gamma, m.horizon)
    r = np.random.default_rng(0).normal(size=(44, m.n_states))
    big = k(r)
    assert all(np.array_equal(big[i], k(r[i:i + 1])[0]) for i in (0, 7, 43))


@pytest.mark.parametrize(("env", "seed"), [("four_rooms_9x9", 11), ("frozen_lake_5x5", 3)])
def test_three_slot_sums_give_the_four_slot_bits(env, seed):
    """Slot 3 is padding on every row of the paper's grid worlds, so both kernels read 3 slots; with
    4 (the padding's ``0 * V[sink]`` added, its scatter into the sink made) every byte is the same."""
    from reward_privacy import solvers
    from reward_privacy.observers import _mce_kernel as mk

    m = envs.make(env, seed)
    k = LearnerOccupancy(m.P, m.start, m.gamma, m.horizon)
    assert k.k_used == 3
    rT = np.random.default_rng(seed).normal(size=(k.S, 5)) * 2.0
    outs = []
    for slots in (3, 4):
        pi, out = np.empty((k.H, k.A, k.S, 5)), np.empty((k.S, 5))
        mk._occupancy_kernel4(k.nxt, k.prob, rT, k.start, k.gamma, k.H, k.terms, k.A, pi, out, slots)
        outs.append(out.tobytes())
    assert outs[0] == outs[1]

    nxt, prob = mk.padded_successors(m.P)
    assert mk.successor_slots(nxt, m.n_states) == 3
    th = np.random.default_rng(seed).normal(size=m.n_states)
    pol = np.ascontiguousarray(solvers.soft_vi(m, th, inverse_temperature=1.0).policy)
    h3, h4 = (mk.hessian_kernel4(nxt, prob, pol, np.ascontiguousarray(m.start), float(m.gamma), s) for s in (3, 4))
    assert all(a.tobytes() == b.tobytes() for a, b in zip(h3, h4))


def test_successor_slots_keeps_four_where_a_row_has_four_successors():
    from reward_privacy.observers._mce_kernel import padded_successors, successor_slots

    P = np.zeros((5, 2, 5))
    P[:, :, 0] = 1.0
    assert successor_slots(padded_successors(P)[0], 5) == 3
    P[1, 1] = [0.1, 0.2, 0.3, 0.4, 0.0]  # one row with 4 successors
    assert successor_slots(padded_successors(P)[0], 5) == 4
    P[1, 1] = 0.2  # 5 successors: K = 5, the generic kernel
    assert successor_slots(padded_successors(P)[0], 5) == 5
