"""The authors' Four Rooms: free cells, seed 11's doors and means, the rules cell by cell, rewards."""

from __future__ import annotations

import numpy as np
import pytest

import env_reference as ref
from reward_privacy.envs.four_rooms import four_rooms


@pytest.mark.parametrize("room_size,seeds,free", [(4, [11, 15, 18, 76, 79, 0, 1, 2, 3, 4], 72),
                                                   (6, [43, 76, 78, 79, 83], 156)])
def test_free_cell_counts(room_size, seeds, free):
    g = 2 * room_size + 1
    for seed in seeds:
        mdp, lay = four_rooms(seed, room_size, return_layout=True)
        assert int((~lay.wall).sum()) == free
        assert mdp.n_states == g * g and mdp.grid_shape == (g, g)
        assert mdp.name == f"four_rooms_{g}x{g}-seed{seed}"
        assert mdp.gamma == 0.99 and mdp.horizon == 500


def test_seed_11_layout_and_room_means():
    _, lay = four_rooms(11, 4, return_layout=True)
    np.testing.assert_allclose(lay.room_means, [-0.7, -0.5, -0.0, -0.4], atol=1e-12)
    assert lay.vertical_doors.tolist() == [2, 3, 5, 6]
    assert lay.horizontal_doors.tolist() == [1, 3, 6, 7]
    assert lay.wall[4, 4]  # the centre stays a wall
    assert not lay.wall[[2, 3, 5, 6], 4].any() and lay.wall[[0, 1, 7, 8], 4].all()
    assert not lay.wall[4, [1, 3, 6, 7]].any() and lay.wall[4, [0, 2, 5, 8]].all()


@pytest.mark.parametrize("seed,m", [(11, 4), (79, 4), (43, 6)])
def test_layout_and_rewards_equal_the_literal_global_stream_procedure(seed, m):
    mdp, lay = four_rooms(seed, m, return_layout=True)
    with ref.global_numpy_state_kept():
        vd, hd = ref.four_rooms_doors(seed, m, m // 2)
        R, means = ref.four_rooms_rewards(seed, lay.wall, m)
    assert lay.vertical_doors.tolist() == vd.tolist() and lay.horizontal_doors.tolist() == hd.tolist()
    np.testing.assert_array_equal(lay.room_means, means)
    np.testing.assert_array_equal(mdp.reward, R)  # nested reseeding + scalar normals, bit for bit


@pytest.mark.parametrize("seed,m", [(15, 4), (78, 6)])
def test_transitions_equal_the_rules_cell_by_cell(seed, m):
    mdp, lay = four_rooms(seed, m, return_layout=True)
    for s in range(mdp.n_states):
        for a in range(4):
            np.testing.assert_array_equal(mdp.P[s, a], ref.four_rooms_step_distribution(lay.wall, s, a))


def test_rewards_walls_doors_start():
    mdp, lay = four_rooms(18, 4, return_layout=True)
    wall = lay.wall.ravel()
    g = 9
    on_lines = (np.arange(81) // g == 4) | (np.arange(81) % g == 4)
    assert np.all(mdp.reward[on_lines] == 0)  # walls and doors
    assert np.all(mdp.reward[~on_lines] != 0)
    np.testing.assert_allclose(mdp.start, ~wall / (~wall).sum(), atol=1e-15)
    # Wall cells are never entered from free cells.
    assert np.all(mdp.P[~wall][:, :, wall] == 0)


def test_n_doors_options():
    seed, m = 5, 6
    expected = np.random.RandomState(seed).randint(1, m)  # dp_eval: randint(1, m) under temporary_seed
    _, lay = four_rooms(seed, m, "random", return_layout=True)
    assert len(lay.vertical_doors) == len(lay.horizontal_doors) == 2 * expected
    _, lay1 = four_rooms(seed, 4, 1, return_layout=True)
    assert int((~lay1.wall).sum()) == 64 + 4
    with pytest.raises(ValueError, match="n_doors"):
        four_rooms(0, 4, 5)
    with pytest.raises(ValueError, match="n_doors"):
        four_rooms(0, 4, "many")
    with pytest.raises(ValueError, match="room_size: 1 is out of range"):
        four_rooms(0, 1)
