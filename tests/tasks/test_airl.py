"""AIRL on a continuous task: a smoke fit, determinism, the stack workarounds, bad inputs."""

import dataclasses
import importlib
import sys

import numpy as np
import pytest
import torch

from reward_privacy import envs, task_rollout
from reward_privacy.observers import airl

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _scripted import goal_seeking_policy  # noqa: E402

TASK = envs.make_task("point_rooms", 0)
TINY = airl.AIRLConfig(total_timesteps=512, n_envs=2, n_steps=128, demo_batch_size=64, ppo_batch_size=64,
                       n_disc_updates_per_round=2, reward_hid_sizes=(16,), potential_hid_sizes=(16,))


@pytest.fixture(scope="module")
def demos():
    return task_rollout.rollouts(TASK, goal_seeking_policy(TASK), 3, seed=0)


def test_scripted_demonstrator_reaches_the_best_lattice_point(demos):
    goal = TASK.lattice[np.argmax(TASK.reward(TASK.lattice))]
    assert np.abs(demos.obs[:, -1] - goal).max() < 0.02


def test_smoke_fit_returns_a_finite_state_reward_and_is_deterministic(demos):
    np.random.seed(123)
    before = np.random.get_state()[1].copy()
    threads = torch.get_num_threads()
    res = airl.fit(TASK, demos, TINY, seed=1)
    # the global generators and torch's thread count are restored after the fit
    assert np.array_equal(np.random.get_state()[1], before) and torch.get_num_threads() == threads
    v = res.reward(TASK.lattice)
    assert res.name == "airl" and v.shape == (len(TASK.lattice),) and v.dtype == np.float64
    assert np.all(np.isfinite(v)) and np.ptp(v) > 0
    assert res.reward(TASK.lattice.reshape(-1, 1, 2)).shape == (len(TASK.lattice), 1)
    assert np.ndim(res.reward(TASK.lattice[0])) == 0
    d = res.diagnostics
    assert d["rounds"] == 2 and d["gen_timesteps"] == 512 and d["disc_steps"] == 4 and d["generator"] == "PPO"
    assert 0.0 <= d["final_disc_acc"] <= 1.0 and d["cpu_seconds"] > 0
    again = airl.fit(TASK, demos, TINY, seed=1)
    assert np.array_equal(v, again.reward(TASK.lattice))
    other = airl.fit(TASK, demos, TINY, seed=2)
    assert not np.array_equal(v, other.reward(TASK.lattice))
    # the recovered reward plugs into the env as a replacement reward
    ep = task_rollout.rollouts(TASK, goal_seeking_policy(TASK), 1, seed=0, reward=res.reward)
    np.testing.assert_allclose(ep.rews[0], res.reward(ep.obs[0, :-1]), rtol=1e-6)


def test_r_hat_is_the_unshaped_state_only_base_net():
    from imitation.rewards.reward_nets import BasicShapedRewardNet

    env = TASK.make_env()
    torch.manual_seed(0)
    shaped = BasicShapedRewardNet(env.observation_space, env.action_space, use_state=True, use_action=False,
                                  use_next_state=False, use_done=False, discount_factor=TASK.gamma)
    base = airl._state_reward_net(shaped)
    assert base is shaped.base
    r_hat = airl._reward_function(base, 2)
    x = torch.as_tensor(TASK.lattice[:5], dtype=torch.float32)
    x2 = torch.as_tensor(TASK.lattice[5:10], dtype=torch.float32)
    acts, done = torch.zeros(5, 2), torch.zeros(5)
    with torch.no_grad():
        g = shaped.base(x, acts, x2, done).double().numpy()
        f = shaped(x, acts, x2, done).double().numpy()  # g(s) + gamma h(s') - h(s)
    np.testing.assert_allclose(r_hat(TASK.lattice[:5]), g, rtol=1e-6)
    assert not np.allclose(f, g)
    with pytest.raises(ValueError, match=r"x: shape \(5, 3\) is not allowed; expected \(\.\.\., 2\)"):
        r_hat(np.zeros((5, 3)))
    with_action = BasicShapedRewardNet(env.observation_space, env.action_space, use_action=True)
    with pytest.raises(TypeError, match="is not a state-only BasicRewardNet"):
        airl._state_reward_net(with_action)


def test_tensorboard_placeholder_is_scoped_to_imitations_import():
    mod = airl._import_airl()
    assert hasattr(mod, "AIRL")
    common = sys.modules["imitation.algorithms.adversarial.common"]
    if importlib.util.find_spec("tensorboard") is None:
        # imitation's module holds the placeholder; nobody else sees it
        with pytest.raises(ImportError, match="tensorboard is not installed"):
            common.thboard.SummaryWriter("x")
        assert "torch.utils.tensorboard" not in sys.modules or sys.modules["torch.utils.tensorboard"] is not common.thboard
        with pytest.raises(ImportError):
            importlib.import_module("torch.utils.tensorboard")


def test_episodes_become_terminal_float32_trajectories(demos):
    trajs = airl.episodes_to_trajectories(demos)
    assert len(trajs) == 3
    t = trajs[0]
    assert t.obs.dtype == np.float32 and t.acts.dtype == np.float32 and t.terminal
    assert t.obs.shape == (TASK.horizon + 1, 2) and t.acts.shape == (TASK.horizon, 2)
    np.testing.assert_allclose(t.obs, demos.obs[0], atol=1e-7)


@pytest.mark.parametrize(
    "field, value, match",
    [
        ("total_timesteps", 0, r"AIRLConfig.total_timesteps: 0 is not allowed; expected an int >= 1"),
        ("total_timesteps", 100, r"AIRLConfig.total_timesteps: 100 is not allowed; expected at least n_envs \* n_steps = 256"),
        ("ppo_batch_size", 100, r"AIRLConfig.ppo_batch_size: 100 is not allowed; expected a divisor of n_envs \* n_steps = 256"),
        ("demo_batch_size", 1000, r"AIRLConfig.demo_batch_size: 1000 is not allowed; expected at most the generator replay buffer's capacity 256"),
        ("disc_lr", -1.0, r"AIRLConfig.disc_lr: -1.0 is not allowed; expected a finite float > 0"),
        ("ppo_gamma", 1.5, r"AIRLConfig.ppo_gamma: 1.5 is not allowed; expected None or a float in \(0, 1\]"),
        ("reward_hid_sizes", [16], r"AIRLConfig.reward_hid_sizes: \[16\] is not allowed; expected a tuple of ints >= 1"),
        ("n_envs", True, r"AIRLConfig.n_envs: True is not allowed; expected an int >= 1"),
    ],
)
def test_bad_config_names_the_field(field, value, match):
    with pytest.raises(ValueError, match=match):
        dataclasses.replace(TINY, **{field: value})


def test_bad_fit_inputs_name_the_field(demos):
    with pytest.raises(ValueError, match="seed: -1 is not allowed; expected an int >= 0"):
        airl.fit(TASK, demos, TINY, seed=-1)
    with pytest.raises(ValueError, match="config: dict is not allowed; expected an AIRLConfig"):
        airl.fit(TASK, demos, {"total_timesteps": 512})
    with pytest.raises(ValueError, match="demos: ndarray is not allowed; expected a task_rollout.Episodes"):
        airl.fit(TASK, demos.obs, TINY)
    short = task_rollout.Episodes(demos.obs[:, :51], demos.acts[:, :50], demos.rews[:, :50])
    with pytest.raises(ValueError, match="demos.obs: 50 steps per episode is not allowed; expected the task's horizon 100"):
        airl.fit(TASK, short, TINY)
    bad = task_rollout.Episodes(demos.obs.copy(), demos.acts.copy(), demos.rews)
    bad.acts[0, 0, 0] = np.nan
    with pytest.raises(ValueError, match="demos.acts: contains NaN or inf"):
        airl.fit(TASK, bad, TINY)
    with pytest.raises(ValueError, match=r"demos.obs: shape \(3, 101, 3\) is not allowed; expected \(N >= 1, H \+ 1 >= 2, 2\)"):
        airl.fit(TASK, task_rollout.Episodes(np.zeros((3, 101, 3)), demos.acts, demos.rews), TINY)
