"""The continuous point-mass tasks: gymnasium's checker, seeding, walls, the reward and the registry."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from reward_privacy import envs
from reward_privacy.envs import point_rooms


@pytest.mark.parametrize("name", envs.task_names())
def test_check_env_passes(name):
    env = envs.make_task(name, 3).make_env(render_mode="rgb_array")
    check_env(env, skip_render_check=False)


def test_same_seed_same_task_other_seed_other_reward():
    a, b, c = envs.make_task("point_rooms", 5), envs.make_task("point_rooms", 5), envs.make_task("point_rooms", 6)
    x = a.lattice
    assert np.array_equal(a.reward(x), b.reward(x))
    assert not np.allclose(a.reward(x), c.reward(x))


def test_bumps_have_distinct_heights_and_clear_centres():
    walls = point_rooms.layout("four_rooms")
    bumps = point_rooms.bump_parameters(walls, 11)
    assert len(set(np.round(bumps.heights, 12))) == point_rooms.N_BUMPS
    assert np.all(point_rooms.wall_distance(walls, bumps.centres) > point_rooms.WALL_CLEARANCE)
    # the reward peaks near the highest bump
    top = bumps.centres[np.argmax(bumps.heights)]
    assert bumps(top) >= bumps.heights.max()


def test_reward_is_vectorised_and_matches_the_sum_of_bumps():
    task = envs.make_task("point_zigzag", 2)
    x = task.sample_states(np.random.default_rng(0), 50)
    b = point_rooms.bump_parameters(point_rooms.layout("zigzag"), 2)
    loop = [sum(h * np.exp(-np.sum((xi - c) ** 2) / (2 * w**2)) for c, h, w in zip(b.centres, b.heights, b.widths))
            for xi in x]
    np.testing.assert_allclose(task.reward(x), loop, rtol=1e-12)
    assert task.reward(x.reshape(5, 10, 2)).shape == (5, 10)


def test_a_wall_blocks_and_a_door_lets_through():
    walls = point_rooms.layout("four_rooms")
    # across the vertical wall x0 = 0.5 at x1 = 0.1 (wall), and at x1 = 0.26 (the door 0.2..0.32)
    assert point_rooms.blocked(walls, np.array([0.48, 0.1]), np.array([0.52, 0.1]))
    assert not point_rooms.blocked(walls, np.array([0.48, 0.26]), np.array([0.52, 0.26]))
    # ending on the wall is blocked; moving along one room is not
    assert point_rooms.blocked(walls, np.array([0.45, 0.1]), np.array([0.5, 0.1]))
    assert not point_rooms.blocked(walls, np.array([0.1, 0.1]), np.array([0.4, 0.4]))


def test_episodes_never_leave_the_free_space_and_are_seeded():
    task = envs.make_task("point_rooms", 0)
    walls = point_rooms.layout("four_rooms")

    def run(seed):
        env = task.make_env()
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        xs, rs = [obs], []
        for _ in range(task.horizon):
            obs, r, term, trunc, _ = env.step(env.action_space.sample())
            xs.append(obs)
            rs.append(r)
            assert not term
        assert trunc
        return np.array(xs), np.array(rs)

    xs, rs = run(7)
    assert len(rs) == task.horizon
    assert np.all(point_rooms.free_mask(walls, xs.astype(np.float64)))
    # the reward of a step is the pre-step state's
    np.testing.assert_allclose(rs[0], task.reward(xs[0].astype(np.float64)), rtol=1e-6)
    xs2, rs2 = run(7)
    assert np.array_equal(xs, xs2) and np.array_equal(rs, rs2)
    assert not np.array_equal(xs, run(8)[0])


def test_rooms_are_separated_except_through_doors():
    """A straight push right from the lower-left room at a wall height stops at the wall."""
    env = envs.make_task("point_rooms", 0).make_env()
    env.reset(seed=0)
    env.unwrapped._x = np.array([0.3, 0.1])
    for _ in range(20):
        obs, *_ = env.step(np.array([1.0, 0.0], dtype=np.float32))
    assert obs[0] < 0.5


def test_coverage_sampler_and_lattice_are_free_states():
    task = envs.make_task("point_rooms", 1)
    walls = point_rooms.layout("four_rooms")
    x = task.sample_states(np.random.default_rng(3), 1000)
    assert x.shape == (1000, 2) and np.all(point_rooms.free_mask(walls, x))
    assert np.array_equal(x, task.sample_states(np.random.default_rng(3), 1000))
    assert task.lattice.shape[1] == 2 and 500 < len(task.lattice) <= 625
    assert np.all(point_rooms.free_mask(walls, task.lattice))


def test_render_draws_walls_and_the_agent():
    env = envs.make_task("point_rooms", 0).make_env(render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (128, 128, 3) and img.dtype == np.uint8
    assert (img.sum(axis=-1) == 0).any()  # walls are black
    assert ((img[..., 0] == 220) & (img[..., 1] == 30)).any()  # the agent's red dot


@pytest.mark.parametrize("bad", [("point_nowhere", 0), ("point_rooms", -1), ("point_rooms", 1.5)])
def test_bad_task_input_is_named(bad):
    with pytest.raises(ValueError, match="task name|seed"):
        envs.make_task(*bad)


def test_bad_env_arguments_are_named():
    with pytest.raises(ValueError, match="layout"):
        point_rooms.PointRoomsEnv("maze")
    with pytest.raises(ValueError, match="horizon"):
        point_rooms.PointRoomsEnv(horizon=0)
    env = point_rooms.PointRoomsEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.nan, 0.0]))
    assert isinstance(env, gymnasium.Env)
