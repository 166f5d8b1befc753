"""Episodes and return estimates on continuous tasks."""

import numpy as np
import pytest

from reward_privacy import envs, task_rollout


def _push_right(obs):
    return np.array([1.0, 0.0], dtype=np.float32)


def test_rollouts_are_seeded_and_shaped():
    task = envs.make_task("point_rooms", 0)
    rand = lambda obs: np.random.default_rng(int(obs[0] * 1e6)).uniform(-1, 1, 2)  # noqa: E731
    a = task_rollout.rollouts(task, rand, 3, seed=10)
    b = task_rollout.rollouts(task, rand, 3, seed=10)
    assert a.obs.shape == (3, task.horizon + 1, 2) and a.acts.shape == (3, task.horizon, 2)
    assert a.rews.shape == (3, task.horizon) and a.states.shape == (3 * task.horizon, 2)
    assert np.array_equal(a.obs, b.obs) and np.array_equal(a.rews, b.rews)
    assert not np.array_equal(a.obs, task_rollout.rollouts(task, rand, 3, seed=11).obs)


def test_rewards_are_the_pre_step_states_and_a_replacement_reward_is_used():
    task = envs.make_task("point_rooms", 2)
    ep = task_rollout.rollouts(task, _push_right, 2, seed=0)
    np.testing.assert_allclose(ep.rews, task.reward(ep.obs[:, :-1]), rtol=1e-6)
    ones = task_rollout.rollouts(task, _push_right, 2, seed=0, reward=lambda x: np.ones(np.shape(x)[:-1]))
    assert np.all(ones.rews == 1.0)


def test_return_estimate_against_the_closed_form_and_the_check():
    task = envs.make_task("point_zigzag", 0)
    est = task_rollout.estimate_return(task, _push_right, 4, seed=0, reward=lambda x: np.ones(np.shape(x)[:-1]))
    want = (1 - task.gamma**task.horizon) / (1 - task.gamma)
    assert est.mean == pytest.approx(want) and est.se == pytest.approx(0.0, abs=1e-12) and est.n == 4
    assert est.meets(want) and not est.meets(want + 1e-6)
    undiscounted = task_rollout.estimate_return(task, _push_right, 2, seed=0, gamma=1.0,
                                                reward=lambda x: np.ones(np.shape(x)[:-1]))
    assert undiscounted.mean == pytest.approx(task.horizon)


def test_bad_episode_count_is_named():
    with pytest.raises(ValueError, match="n_episodes"):
        task_rollout.rollouts(envs.make_task("point_rooms", 0), _push_right, 0, seed=0)
