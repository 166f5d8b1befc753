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
