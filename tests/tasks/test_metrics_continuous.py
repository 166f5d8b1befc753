"""Continuous-state metrics: Pearson on the lattice, sampled EPIC's invariances, the rollout metric."""

import numpy as np
import pytest

from reward_privacy import envs, metrics_continuous as mc

TASK = envs.make_task("point_rooms", 0)
GAMMA = TASK.gamma


def _phi(x):
    return np.sin(7.0 * x[..., 0]) + 3.0 * x[..., 1] ** 2


def _epic(ra, rb, seed=0, **kw):
    return mc.epic_sampled(ra, rb, TASK.sample_states, np.random.default_rng(seed), gamma=GAMMA, **kw)


def test_pearson_lattice_of_the_true_reward_and_its_affine_images():
    r = TASK.reward
    assert mc.pearson_lattice(TASK, r) == pytest.approx(1.0)
    assert mc.pearson_lattice(TASK, lambda x: 2.0 * r(x) - 5.0) == pytest.approx(1.0)
    assert mc.pearson_lattice(TASK, lambda x: -r(x)) == pytest.approx(-1.0)
    assert mc.pearson_lattice(TASK, lambda x: -r(x), absolute=True) == pytest.approx(1.0)
    assert np.isnan(mc.pearson_lattice(TASK, lambda x: np.zeros(np.shape(x)[:-1])))


def test_epic_is_zero_under_shaping_scale_and_shift_for_any_sample_size():
    r = TASK.reward
    shaped = mc.TransitionReward(lambda x, x2: r(x) + GAMMA * _phi(x2) - _phi(x))
    affine_shaped = mc.TransitionReward(lambda x, x2: 3.0 * r(x) + 2.0 + GAMMA * _phi(x2) - _phi(x))
    # The shared mean batch makes the phi terms cancel exactly: only rounding is left (the distance is
    # sqrt((1 - rho) / 2), so rounding in rho of 1e-15 shows as about 2e-8).
    for n_mean in (1, 16, 256):
        assert _epic(r, shaped, n_pairs=1024, n_mean=n_mean) < 1e-6
        assert _epic(shaped, affine_shaped, n_pairs=1024, n_mean=n_mean) < 1e-6
    assert _epic(r, lambda x: 0.5 * r(x) + 10.0) < 1e-6
    assert _epic(r, r, n_pairs=3) < 1e-6


def test_epic_of_a_negated_reward_is_one_and_of_a_random_reward_far_from_zero():
    r = TASK.reward
    assert _epic(r, lambda x: -r(x)) == pytest.approx(1.0, abs=1e-6)
    shaped_neg = mc.TransitionReward(lambda x, x2: -r(x) + GAMMA * _phi(x2) - _phi(x))
    assert _epic(r, shaped_neg, n_pairs=1024) == pytest.approx(1.0, abs=1e-6)
    w = np.random.default_rng(5).normal(size=(8, 2))
    rand = lambda x: np.cos(np.asarray(x) @ w.T * 9.0).sum(axis=-1)  # noqa: E731 - an unrelated wiggly reward
    d = _epic(r, rand)
    # rho's sampling sd at n_pairs = 4096 is about 1/64; the distance of an unrelated reward is near
    # 1/sqrt(2) and certainly far from 0.
    assert 0.5 < d < 0.9
    assert mc.pearson_lattice(TASK, rand) == pytest.approx(1.0 - 2.0 * d**2, abs=0.1)


def test_epic_of_state_rewards_is_the_coverage_pearson_distance_and_is_seeded():
    r = TASK.reward
    other = lambda x: r(x) + 0.5 * np.asarray(x)[..., 0]  # noqa: E731
    a, b = _epic(r, other, seed=3), _epic(r, other, seed=3)
    assert a == b and a != _epic(r, other, seed=4)
    drawn = []

    def recording(rng, n):
        drawn.append(TASK.sample_states(rng, n))
        return drawn[-1]

    c = mc.epic_sampled(r, other, recording, np.random.default_rng(3), gamma=GAMMA)
    assert c == a and [len(d) for d in drawn] == [4096, 4096, 256]  # s, s', the mean batch
    s2 = drawn[1]
    rho = np.corrcoef(r(s2), other(s2))[0, 1]
    assert a == pytest.approx(np.sqrt((1 - rho) / 2), abs=1e-9)
    assert np.isnan(_epic(r, lambda x: np.full(np.shape(x)[:-1], 2.0)))
    pure_shaping = mc.TransitionReward(lambda x, x2: GAMMA * _phi(x2) - _phi(x))
    assert np.isnan(_epic(r, pure_shaping, n_pairs=1024))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"gamma": 0.0}, r"gamma: 0.0 is outside the allowed range \(0, 1\]"),
        ({"gamma": "x"}, "gamma: 'x' is not a number"),
        ({"n_pairs": 2}, "n_pairs: 2 is not allowed; expected an int >= 3"),
        ({"n_mean": 0}, "n_mean: 0 is not allowed; expected an int >= 1"),
    ],
)
def test_epic_bad_inputs_name_the_field(kwargs, match):
    args = {"gamma": GAMMA, **kwargs}
    with pytest.raises(ValueError, match=match):
        mc.epic_sampled(TASK.reward, TASK.reward, TASK.sample_states, np.random.default_rng(0), **args)


def test_bad_rewards_and_generators_name_the_field():
    with pytest.raises(ValueError, match="rng: int is not allowed; expected a numpy.random.Generator"):
        mc.epic_sampled(TASK.reward, TASK.reward, TASK.sample_states, 0, gamma=GAMMA)
    with pytest.raises(ValueError, match="rb: float is not allowed; expected a state reward callable or a TransitionReward"):
        _epic(TASK.reward, 1.0)
    with pytest.raises(ValueError, match=r"recovered: returned shape \(3,\) for states \(\d+, 2\); expected \(\d+,\)"):
        mc.pearson_lattice(TASK, lambda x: np.zeros(3))
    with pytest.raises(ValueError, match="recovered: returned NaN or inf"):
        mc.pearson_lattice(TASK, lambda x: np.full(np.shape(x)[:-1], np.nan))


def _toward(goal):
    goal = np.asarray(goal, dtype=np.float64)

    def act(obs):
        d = goal - np.asarray(obs, np.float64)
        return (d / max(np.linalg.norm(d), 1e-9) * min(1.0, np.linalg.norm(d) / 0.05)).astype(np.float32)

    return act


def test_rollout_metric_normalises_with_the_given_learner():
    # A fake learner: "training" on a reward heads for its argmax on the lattice (straight line).
    seen = []

    def learner(task, reward, seed):
        seen.append(reward is None)
        r = task.reward if reward is None else reward
        return _toward(task.lattice[int(np.argmax(r(task.lattice)))])

    out = mc.rollout_continuous(TASK, TASK.reward, learner, seed=1, n_eval_episodes=4)
    assert seen == [False, True]
    assert out["rollout"] == pytest.approx(1.0) and out["rollout_unclipped"] == pytest.approx(1.0)
    assert out["e_star"] > out["e_hat"] and out["j_se"] >= 0
    given = mc.rollout_continuous(TASK, lambda x: -TASK.reward(x), learner, seed=1, n_eval_episodes=4,
                                  e_star=out["e_star"], e_hat=out["e_hat"])
    assert given["rollout"] == 0.0 and given["rollout_unclipped"] < 0.5
    assert np.isnan(given["e_star_se"]) and seen[-1] is False
    with pytest.raises(ValueError, match="e_star: .* must exceed e_hat"):
        mc.rollout_continuous(TASK, TASK.reward, learner, n_eval_episodes=2, e_star=0.0, e_hat=1.0)
    with pytest.raises(ValueError, match="n_eval_episodes: 1 is not allowed; expected an int >= 2"):
        mc.rollout_continuous(TASK, TASK.reward, learner, n_eval_episodes=1)
    with pytest.raises(ValueError, match="learner: int is not allowed"):
        mc.rollout_continuous(TASK, TASK.reward, 3)


def test_sac_learner_runs_on_a_tiny_budget_and_is_seeded():
    sac = mc.SACLearner(total_timesteps=300, learning_starts=100, batch_size=32, buffer_size=1000)
    out = mc.rollout_continuous(TASK, TASK.reward, sac, seed=0, n_eval_episodes=2, e_hat=0.0, e_star=50.0)
    again = mc.rollout_continuous(TASK, TASK.reward, sac, seed=0, n_eval_episodes=2, e_hat=0.0, e_star=50.0)
    assert np.isfinite(out["j"]) and out["j"] == again["j"]
    with pytest.raises(ValueError, match="SACLearner.total_timesteps: 0 is not allowed; expected an int >= 1"):
        mc.SACLearner(total_timesteps=0)
