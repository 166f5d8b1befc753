"""Random MDP: the spec's verified sizes, pymdptoolbox's documented example, the literal draw order."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import env_reference as ref
from reward_privacy.envs.random_mdp import mdptoolbox_rand_transitions, random_mdp

SIZES = {9: (40, 7), 54: (33, 4), 105: (28, 7), 189: (28, 7), 202: (31, 9),
         0: (40, 7), 1: (33, 13), 2: (36, 15), 3: (38, 10), 4: (38, 9)}


@pytest.mark.parametrize("seed", sorted(SIZES))
def test_sizes_match_the_verified_table(seed):
    mdp = random_mdp(seed)
    assert (mdp.n_states, mdp.n_actions) == SIZES[seed]
    assert mdp.name == f"random_mdp-seed{seed}"


def test_pymdptoolbox_documented_example():
    # example.rand's docstring: numpy.random.seed(0); rand(4, 3) prints these rows (8 digits).
    P = mdptoolbox_rand_transitions(np.random.RandomState(0), 4, 3)
    assert P.shape == (3, 4, 4)
    np.testing.assert_allclose(P[0, 0], [0.21977283, 0.14889403, 0.30343592, 0.32789723], atol=5e-9)
    np.testing.assert_allclose(P[0, 2], [0.0, 0.43718772, 0.54480359, 0.01800869], atol=5e-9)
    np.testing.assert_allclose(P[1, 3], [0.41299411, 0.0, 0.58369957, 0.00330633], atol=5e-9)
    np.testing.assert_array_equal(P[2, 2], [1.0, 0.0, 0.0, 0.0])  # an empty mask filled by randint
    np.testing.assert_array_equal(P[2, 3], [0.0, 0.0, 1.0, 0.0])


@pytest.mark.parametrize("seed,a_size", [(9, None), (202, None), (1, None), (3, 4), (0, 4)])
def test_equals_the_literal_global_stream_procedure(seed, a_size):
    with ref.global_numpy_state_kept():
        P_ass, R = ref.random_mdp(seed, a_size=a_size)
    mdp = random_mdp(seed, n_actions=a_size)
    np.testing.assert_array_equal(mdp.P, np.swapaxes(P_ass, 0, 1))
    np.testing.assert_array_equal(mdp.reward, R)


def test_given_action_count_keeps_the_drawn_state_count():
    # dp_eval passes a_size=4: S is still drawn first, so it is the same as without it.
    for seed in range(5):
        assert random_mdp(seed, n_actions=4).n_states == random_mdp(seed).n_states
        assert random_mdp(seed, n_actions=4).n_actions == 4


def test_structure():
    mdp = random_mdp(54)
    assert mdp.gamma == 0.9 and mdp.horizon == 100
    np.testing.assert_array_equal(mdp.start, np.eye(mdp.n_states)[0])
    assert mdp.reward.shape == (33,) and mdp.reward.min() >= -1 and mdp.reward.max() < 1
    density = (mdp.P > 0).mean()
    assert 0.35 < density < 0.65  # about half of each row is in the support


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_any_seed_gives_a_valid_mdp_in_range(seed):
    mdp = random_mdp(seed)
    assert 28 <= mdp.n_states <= 40 and 2 <= mdp.n_actions <= 15
    assert np.all(np.abs(mdp.P.sum(-1) - 1) < 1e-12)


def test_bad_sizes_are_refused():
    with pytest.raises(ValueError, match="n_states"):
        random_mdp(0, n_states=1)
    with pytest.raises(ValueError, match="n_actions"):
        random_mdp(0, n_actions=2.5)
    with pytest.raises(ValueError, match="seed"):
        random_mdp(-1)
