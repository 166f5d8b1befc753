"""Exact MCE-IRL: the dual's gradient, Theorem 1 (claim C1) and a negative control."""

from __future__ import annotations

import numpy as np
import pytest

from reward_privacy import metrics, solvers
from reward_privacy.observers import mce_exact, observe

from .helpers import meir, random_mdp


def test_gradient_matches_finite_differences() -> None:
    mdp = random_mdp(0, n_states=8, n_actions=3, horizon=25, gamma=0.9)
    rng = np.random.default_rng(1)
    demo = solvers.occupancy(mdp, solvers.soft_vi(mdp, inverse_temperature=2.0).policy).state
    theta = rng.normal(size=8)
    _, grad, D = mce_exact.dual(mdp, theta, demo)
    np.testing.assert_allclose(grad, D - demo)
    eps = 1e-6
    fd = np.array([
        (mce_exact.dual(mdp, theta + eps * e, demo)[0] - mce_exact.dual(mdp, theta - eps * e, demo)[0]) / (2 * eps)
        for e in np.eye(8)
    ])
    np.testing.assert_allclose(grad, fd, atol=1e-7)
    # the learner occupancy is the t < H one: mass sum_{t<H} gamma^t and equal to solvers.occupancy
    pi = solvers.soft_vi(mdp, theta).policy
    np.testing.assert_allclose(D, solvers.occupancy(mdp, pi).state, atol=1e-12)


def test_hessian_matches_finite_differences_of_the_gradient() -> None:
    mdp = random_mdp(1, n_states=7, n_actions=3, horizon=15, gamma=0.9)
    demo = meir(mdp, 0.5).state_occupancy
    theta = np.random.default_rng(0).normal(size=7)
    f, grad, H = mce_exact.dual_hessian(mdp, theta, demo)
    f0, grad0, _ = mce_exact.dual(mdp, theta, demo)
    assert f == pytest.approx(f0) and np.allclose(grad, grad0)
    eps = 1e-6
    fd = np.stack([(mce_exact.dual(mdp, theta + eps * e, demo)[1] - mce_exact.dual(mdp, theta - eps * e, demo)[1])
                   / (2 * eps) for e in np.eye(7)])
    np.testing.assert_allclose(H, fd, atol=1e-8)
    np.testing.assert_allclose(H @ np.ones(7), 0.0, atol=1e-12)  # a constant shift changes nothing
    assert np.linalg.eigvalsh(H).min() > -1e-12  # convex


@pytest.mark.parametrize(
    ("seed", "S", "A", "H", "gamma", "fraction"),
    [(0, 12, 3, 40, 0.9, 0.2), (1, 12, 3, 40, 0.9, 0.9), (2, 20, 2, 60, 0.95, 0.5), (3, 30, 5, 100, 0.9, 0.7)],
)
def test_theorem1_recovers_lambda_r_plus_c(seed: int, S: int, A: int, H: int, gamma: float, fraction: float) -> None:
    mdp = random_mdp(seed, S, A, H, gamma)
    m = meir(mdp, fraction)
    assert 0 < m.lam < 250
    res = observe("mce_exact", mdp, state_occupancy=m.state_occupancy)
    theta = res.reward
    assert res.diagnostics["converged"]
    if seed == 0:  # the L-BFGS solver reaches the same solution
        alt = observe("mce_exact", mdp, state_occupancy=m.state_occupancy, method="lbfgs", max_iter=5000)
        np.testing.assert_allclose(alt.reward, theta, atol=1e-6)
    assert metrics.pearson(mdp.reward, theta) > 0.9999
    assert metrics.epic(mdp.reward, theta, gamma=0.99) < 1e-3
    slope = np.polyfit(mdp.reward, theta, 1)[0]
    assert slope == pytest.approx(m.lam, rel=1e-4)
    clipped, unclipped = metrics.rollout(mdp, theta)
    assert clipped == pytest.approx(1.0, abs=1e-6)
    # the recovered reward's soft-optimal policy is the MEIR policy itself
    pi = solvers.soft_vi(mdp, theta).policy
    assert np.max(np.abs(pi - m.policy)) < 1e-6


def test_negative_control_recovers_the_other_reward() -> None:
    mdp = random_mdp(7, n_states=12, n_actions=3, horizon=40)
    r2 = np.random.default_rng(99).uniform(-1, 1, 12)
    demo = solvers.solve(mdp, r2, inverse_temperature=3.0).state_occupancy  # optimal for 3 r2, not r
    theta = observe("mce_exact", mdp, state_occupancy=demo).reward
    assert metrics.pearson(r2, theta) > 0.9999
    assert metrics.pearson(mdp.reward, theta) == pytest.approx(metrics.pearson(mdp.reward, r2), abs=1e-4)


def test_demo_mass_is_rescaled_and_deterministic() -> None:
    mdp = random_mdp(4, n_states=8, n_actions=2, horizon=20)
    demo = meir(mdp, 0.5).state_occupancy
    a = mce_exact.observe(mdp, state_occupancy=demo)
    b = mce_exact.observe(mdp, state_occupancy=3.0 * demo)
    assert b.diagnostics["demo_rescale"] == pytest.approx(1 / 3)
    np.testing.assert_allclose(a.reward, b.reward, atol=1e-6)
    assert np.array_equal(a.reward, mce_exact.observe(mdp, state_occupancy=demo).reward)
    with pytest.raises(ValueError, match="params"):
        mce_exact.observe(mdp, state_occupancy=demo, lr=0.1)


@pytest.mark.parametrize("env, seed", [("four_rooms_9x9", 11), ("frozen_lake_5x5", 3)])
def test_compiled_hessian_equals_numpy_recursion(env, seed):
    """The compiled forward-mode Hessian (grid worlds) against the numpy recursion, and against
    central differences of the exact gradient."""
    from reward_privacy import envs
    from reward_privacy.observers.mce_exact import _dual_hessian_numpy, dual, dual_hessian

    mdp = envs.make(env, seed)
    rng = np.random.default_rng(5)
    th, demo = rng.normal(size=mdp.n_states), rng.random(mdp.n_states)
    f1, g1, h1 = dual_hessian(mdp, th, demo)
    f2, g2, h2 = _dual_hessian_numpy(mdp, th, demo)
    assert f1 == f2 and np.array_equal(g1, g2)
    np.testing.assert_allclose(h1, h2, rtol=0, atol=1e-12 * np.abs(h2).max())
    j, eps = int(np.argmax(demo)), 1e-5
    e = np.zeros(mdp.n_states)
    e[j] = eps
    fd = (dual(mdp, th + e, demo)[1] - dual(mdp, th - e, demo)[1]) / (2 * eps)
    np.testing.assert_allclose(h1[j], fd, rtol=0, atol=1e-6 * max(1.0, np.abs(fd).max()))
