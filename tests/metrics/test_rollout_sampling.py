"""Sampled demonstrations (rollout.py): seeded, vectorised, and unbiased for the exact occupancy."""

from __future__ import annotations

import numpy as np
import pytest

from reward_privacy import rollout, solvers

from conftest import random_tabular_mdp


def test_empirical_occupancy_converges_to_exact() -> None:
    mdp = random_tabular_mdp(np.random.default_rng(0), n_states=6, n_actions=3, horizon=12, gamma=0.9)
    pi = solvers.soft_vi(mdp, inverse_temperature=2.0).policy  # time-varying (H, S, A)
    traj = rollout.sample_trajectories(mdp, pi, 20_000, np.random.default_rng(1))
    assert traj.states.shape == (20_000, 13) and traj.actions.shape == (20_000, 12)
    exact = solvers.occupancy(mdp, pi).state
    emp_h = rollout.empirical_occupancy(mdp, traj, terms="H")
    # Monte-Carlo error: per-trajectory counts are bounded by the mass (< 8), so sd/sqrt(n) < 0.06
    assert np.max(np.abs(emp_h - exact)) < 0.05
    emp = rollout.empirical_occupancy(mdp, traj)
    assert emp.sum() == pytest.approx(sum(0.9**t for t in range(13)))
    assert emp_h.sum() == pytest.approx(solvers.total_mass(0.9, 12))
    # the (H+1)-th term is gamma^H times the final-state frequency
    final = np.bincount(traj.states[:, -1], minlength=6) / 20_000
    np.testing.assert_allclose(emp - emp_h, 0.9**12 * final, atol=1e-12)
    # actions follow the policy: empirical action frequencies at t = 0 from the start state 0
    a0 = np.bincount(traj.actions[:, 0], minlength=3) / 20_000
    np.testing.assert_allclose(a0, pi[0, 0], atol=0.02)


def test_stationary_policy_seeded_and_deterministic_transitions() -> None:
    mdp = random_tabular_mdp(np.random.default_rng(2), n_states=5, n_actions=2, horizon=7)
    pi = np.tile([1.0, 0.0], (5, 1))
    t1 = rollout.sample_trajectories(mdp, pi, 50, np.random.default_rng(3))
    t2 = rollout.sample_trajectories(mdp, pi, 50, np.random.default_rng(3))
    assert np.array_equal(t1.states, t2.states) and np.array_equal(t1.actions, t2.actions)
    assert np.all(t1.actions == 0)
    assert np.all(t1.states[:, 0] == 0)  # start is state 0
    t3 = rollout.sample_trajectories(mdp, pi, 50, np.random.default_rng(4))
    assert not np.array_equal(t1.states, t3.states)
    # every observed transition has positive probability
    assert np.all(mdp.P[t1.states[:, :-1], t1.actions, t1.states[:, 1:]] > 0)


def test_bad_inputs() -> None:
    mdp = random_tabular_mdp(np.random.default_rng(5), n_states=4, n_actions=2, horizon=3)
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="policy"):
        rollout.sample_trajectories(mdp, np.ones((4, 3)) / 3, 5, rng)
    with pytest.raises(ValueError, match="n"):
        rollout.sample_trajectories(mdp, np.ones((4, 2)) / 2, 0, rng)
    with pytest.raises(ValueError, match="rng"):
        rollout.sample_trajectories(mdp, np.ones((4, 2)) / 2, 2, 0)  # type: ignore[arg-type]
    traj = rollout.sample_trajectories(mdp, np.ones((4, 2)) / 2, 2, rng)
    with pytest.raises(ValueError, match="terms"):
        rollout.empirical_occupancy(mdp, traj, terms="H+2")
