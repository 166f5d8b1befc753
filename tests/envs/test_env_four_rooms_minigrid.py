"""Minigrid's Four Rooms: layout read back with grid.get, P against Minigrid's forward moves, renderer."""

from __future__ import annotations

import numpy as np
import pytest
from minigrid.core.grid import Grid
from minigrid.core.world_object import Wall

import env_reference as ref
from reward_privacy.envs.four_rooms import four_rooms
from reward_privacy.envs.four_rooms_minigrid import four_rooms_minigrid, minigrid_env, render_four_rooms

N = 19
# our action (0 up, 1 right, 2 down, 3 left) -> Minigrid agent_dir (0 right, 1 down, 2 left, 3 up)
TO_DIR = {0: 3, 1: 0, 2: 1, 3: 2}
PERP = {0: (3, 1), 1: (0, 2), 2: (3, 1), 3: (0, 2)}


def _forward(env, s, a):
    """Minigrid's own forward move from state s (= y * 19 + x) heading our compass action a."""
    u = env.unwrapped
    y, x = divmod(s, N)
    u.agent_pos = (x, y)
    u.agent_dir = TO_DIR[a]
    u.step_count = 0
    u.step(u.actions.forward)
    nx, ny = u.agent_pos
    return int(ny) * N + int(nx)


@pytest.mark.parametrize("seed", [0, 11, 43])
def test_layout_is_read_from_the_minigrid_grid(seed):
    mdp, lay = four_rooms_minigrid(seed, return_layout=True)
    grid = minigrid_env(seed).unwrapped.grid
    walls = np.array([[grid.get(x, y) is not None and grid.get(x, y).type == "wall" for x in range(N)]
                      for y in range(N)])
    np.testing.assert_array_equal(lay.wall, walls)
    assert int((~walls).sum()) == 17 * 17 - 33 + 4  # interior minus the cross, plus 4 doors
    assert grid.get(lay.goal[1], lay.goal[0]).type == "goal"
    np.testing.assert_allclose(mdp.start, (~walls).ravel() / (~walls).sum(), atol=1e-15)
    assert mdp.grid_shape == (N, N) and mdp.name == f"four_rooms_minigrid_19x19-seed{seed}"


def test_1000_random_steps_match_minigrid_moves_and_slips():
    seed = 3
    mdp, lay = four_rooms_minigrid(seed, return_layout=True)
    env = minigrid_env(seed)
    rng = np.random.default_rng(0)
    free = np.flatnonzero(~lay.wall.ravel())
    for _ in range(1000):
        s, a = int(rng.choice(free)), int(rng.integers(4))
        intended = _forward(env, s, a)
        assert int(np.argmax(mdp.P[s, a])) == intended  # the deterministic move
        expect = np.zeros(mdp.n_states)
        expect[intended] += 0.7
        for b in PERP[a]:
            expect[_forward(env, s, b)] += 0.15
        np.testing.assert_allclose(mdp.P[s, a], expect, atol=1e-15)


def test_rewards_follow_the_authors_scheme_on_this_layout():
    seed = 11
    mdp, lay = four_rooms_minigrid(seed, return_layout=True)
    with ref.global_numpy_state_kept():
        R, means = ref.four_rooms_rewards(seed, lay.wall, N // 2)
    np.testing.assert_array_equal(mdp.reward, R)
    np.testing.assert_array_equal(lay.room_means, means)
    door = ~lay.wall & ((np.arange(N)[:, None] == 9) | (np.arange(N)[None, :] == 9))
    assert int(door.sum()) == 4 and np.all(mdp.reward.reshape(N, N)[door | lay.wall] == 0)


def test_renderer_without_heat_is_minigrids_grid_render():
    mdp, lay = four_rooms_minigrid(0, return_layout=True)
    grid = Grid(N, N)
    for y, x in np.argwhere(lay.wall):
        grid.set(int(x), int(y), Wall())
    img = render_four_rooms(mdp, tile_size=16)
    np.testing.assert_array_equal(img, grid.render(16, agent_pos=(-1, -1)))


def test_renderer_heat_map_and_frame():
    mdp = four_rooms(11, 4)
    ts = 16
    heat = np.zeros(81)
    heat[0] = 1.0
    img = render_four_rooms(mdp, heat, tile_size=ts, alpha=1.0)
    assert img.shape == (11 * ts, 11 * ts, 3) and img.dtype == np.uint8  # a wall frame is added
    wall_tile = Grid.render_tile(Wall(), tile_size=ts)
    np.testing.assert_array_equal(img[:ts, :ts], wall_tile)  # frame corner
    cell0 = img[ts:2 * ts, ts:2 * ts].reshape(-1, 3)
    cell1 = img[ts:2 * ts, 2 * ts:3 * ts].reshape(-1, 3)
    import matplotlib

    top = np.rint(np.array(matplotlib.colormaps["magma"](1.0)[:3]) * 255)
    np.testing.assert_array_equal(cell0[0], top)  # opaque heat colour of the maximum
    assert not np.array_equal(cell0, cell1)
    np.testing.assert_array_equal(img[5 * ts:6 * ts, ts:2 * ts], wall_tile)  # row 4 col 0 is a wall
    with pytest.raises(ValueError, match="heat"):
        render_four_rooms(mdp, np.zeros(5))
