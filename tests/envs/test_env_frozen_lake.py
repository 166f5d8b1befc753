"""Frozen Lake: hole counts, the gymnasium model, 1000 gymnasium steps, the reward draw."""

from __future__ import annotations

import numpy as np
import pytest

import env_reference as ref
from reward_privacy.envs.frozen_lake import frozen_lake, frozen_lake_map, gymnasium_env

HOLES = [(5, [0, 3, 12, 39, 46], [6, 3, 7, 3, 3]), (5, [0, 1, 2, 3, 4], [6, 4, 3, 3, 5]),
         (10, [0, 1, 2, 3, 4], [26, 23, 18, 17, 22])]


@pytest.mark.parametrize("size,seeds,counts", HOLES)
def test_hole_counts(size, seeds, counts):
    got = []
    for seed in seeds:
        mdp = frozen_lake(seed, size)
        got.append(int((mdp.reward == -1).sum()))
        assert mdp.grid_shape == (size, size) and mdp.baseline == "zero"
        assert mdp.name == f"frozen_lake_{size}x{size}-seed{seed}"
    assert got == counts


@pytest.mark.parametrize("seed,size", [(0, 5), (39, 5), (2, 10)])
def test_transitions_equal_gymnasium_model_except_the_goal(seed, size):
    desc = frozen_lake_map(seed, size)
    mdp = frozen_lake(seed, size)
    S = size * size
    P_env = np.zeros((S, 4, S))
    for s, by_a in gymnasium_env(desc).P.items():
        for a, outs in by_a.items():
            for p, s2, _r, _done in outs:
                P_env[s, a, s2] += p
    np.testing.assert_allclose(mdp.P[:-1], P_env[:-1], rtol=0, atol=1e-15)
    assert np.all(np.abs(mdp.P.sum(-1) - 1) <= 1e-8)
    holes = np.flatnonzero(np.array(list("".join(desc))) == "H")
    for h in holes:  # absorbing
        np.testing.assert_array_equal(mdp.P[h], np.eye(S)[[h] * 4])
    # The goal is an ordinary bottom-right cell (spec 1.3's listed moves).
    g, left, up = S - 1, S - 2, S - 1 - size
    third = 1.0 / 3.0
    expect = np.zeros((4, S))
    expect[0, [left, up, g]] = third
    expect[1, [g, left]] = [2 * third, third]
    expect[2, [g, up]] = [2 * third, third]
    expect[3, [up, g, left]] = third
    np.testing.assert_allclose(mdp.P[g], expect, atol=1e-15)


def test_1000_gymnasium_steps_follow_P():
    seed, size = 12, 5
    mdp = frozen_lake(seed, size)
    env = gymnasium_env(frozen_lake_map(seed, size))
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    counts = np.zeros_like(mdp.P)
    s = int(env.s)
    for _ in range(1000):
        a = int(rng.integers(4))
        s2, _r, terminated, _t, _i = env.step(a)
        counts[s, a, s2] += 1
        if terminated:
            env.reset(seed=int(rng.integers(2**31)))
        s = int(env.unwrapped.s)
    assert np.all(mdp.P[counts > 0] > 0)  # every observed move is in P's support
    n_sa = counts.sum(-1, keepdims=True)
    seen = n_sa[..., 0] > 0
    # Pooled chi-square: sum over visited (s, a) of (count - n p)^2 / (n p) on P's support.
    expected = (n_sa * mdp.P)[seen]
    obs = counts[seen]
    sup = expected > 0
    chi2 = float((((obs - expected) ** 2)[sup] / expected[sup]).sum())
    dof = int(sup.sum() - seen.sum())
    assert chi2 < dof + 6 * np.sqrt(2 * dof)


def test_many_steps_from_one_state_match_the_slip_probabilities():
    seed, size = 0, 5
    mdp = frozen_lake(seed, size)
    env = gymnasium_env(frozen_lake_map(seed, size))
    env.reset(seed=1)
    counts = np.zeros(mdp.n_states)
    for _ in range(1000):
        env.unwrapped.s = 7
        s2, *_ = env.step(1)
        counts[s2] += 1
    p = mdp.P[7, 1]
    sd = np.sqrt(1000 * p * (1 - p))
    assert np.all(np.abs(counts - 1000 * p) <= 5 * sd + 1e-9)


@pytest.mark.parametrize("seed,size", [(0, 5), (46, 5), (4, 10)])
def test_rewards_and_start(seed, size):
    desc = frozen_lake_map(seed, size)
    with ref.global_numpy_state_kept():
        R = ref.frozen_lake_rewards(seed, desc)
    mdp = frozen_lake(seed, size)
    np.testing.assert_array_equal(mdp.reward, R)
    free = R != -1
    assert np.all((R[free] >= 0) & (R[free] < 1))
    np.testing.assert_allclose(mdp.start, free / free.sum(), atol=1e-15)
    assert mdp.gamma == 0.9 and mdp.horizon == 150


def test_bad_size_is_refused():
    with pytest.raises(ValueError, match="size: 2 is out of range"):
        frozen_lake(0, 2)
