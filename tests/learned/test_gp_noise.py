"""The DQFN functional noise: OU-GP covariance, Markov bridge = exact Gaussian conditioning."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reward_privacy.baselines.gp_noise import FunctionalNoise, bridge_moments, ou_kernel


def _exact_conditional(x: float, pts: np.ndarray) -> tuple[np.ndarray, float]:
    """Weights and variance of n(x) given n(pts) by dense Gaussian conditioning (unit variance)."""
    K = ou_kernel(pts[:, None], pts[None, :])
    k = ou_kernel(x, pts)
    w = np.linalg.solve(K, k)
    return w, float(1.0 - k @ w)


@settings(max_examples=60, deadline=None)
@given(
    pts=st.lists(st.integers(0, 60), min_size=1, max_size=8, unique=True),
    x=st.integers(0, 60),
)
def test_bridge_equals_dense_conditioning_on_all_points(pts: list[int], x: int) -> None:
    pts_a = np.array(sorted(p for p in pts if p != x), dtype=float)
    if pts_a.size == 0:
        return
    w, var = _exact_conditional(float(x), pts_a)
    left = pts_a[pts_a < x].max() if (pts_a < x).any() else None
    right = pts_a[pts_a > x].min() if (pts_a > x).any() else None
    wl, wr, var_b = bridge_moments(float(x), left, right)
    w_b = np.zeros_like(w)
    if left is not None:
        w_b[pts_a == left] = wl
    if right is not None:
        w_b[pts_a == right] = wr
    # Markov property: only the two nearest neighbours carry weight, and the weights/variance match.
    np.testing.assert_allclose(w_b, w, atol=1e-9)
    assert var_b == pytest.approx(var, abs=1e-9)


def test_right_extrapolation_uses_nearest_point_not_min() -> None:
    # Two sampled points far apart on the left; a new point just right of the larger one must follow it.
    wl, wr, var = bridge_moments(11.0, 10.0, None)
    assert wl == pytest.approx(np.exp(-1.0)) and wr == 0.0
    vals = []
    for i in range(400):
        n = FunctionalNoise(1.0, 1, np.random.default_rng(i))
        n.sample(np.array([0.0, 10.0]))  # then overwrite the two values with known ones
        n._vals = {0.0: np.array([-5.0]), 10.0: np.array([5.0])}
        vals.append(n.sample(np.array([11]))[0, 0])
    assert np.mean(vals) == pytest.approx(5.0 * np.exp(-1.0), abs=0.15)


def test_empirical_covariance_random_order() -> None:
    sigma, xs = 0.7, np.array([0, 1, 2, 4, 7, 8, 12])
    n_draws, A = 6000, 2
    rng = np.random.default_rng(1)
    noise = FunctionalNoise(sigma, A, rng)
    samples = np.empty((n_draws, xs.size, A))
    for i in range(n_draws):
        noise.reset()
        order = rng.permutation(xs.size)
        samples[i, order] = noise.sample(xs[order])
    target = sigma**2 * ou_kernel(xs[:, None], xs[None, :])
    for a in range(A):
        emp = np.cov(samples[:, :, a], rowvar=False)
        np.testing.assert_allclose(emp, target, atol=0.035)
    # the action copies are independent
    cross = np.mean(samples[:, :, 0] * samples[:, :, 1])
    assert abs(cross) < 0.03


def test_repeats_stable_reset_and_seeded() -> None:
    a = FunctionalNoise(1.0, 4, np.random.default_rng(3))
    v = a.sample(np.array([5, 2, 5, 9, 2]))
    assert v.shape == (5, 4)
    np.testing.assert_array_equal(v[0], v[2])
    np.testing.assert_array_equal(v[1], v[4])
    assert len(a) == 3
    b = FunctionalNoise(1.0, 4, np.random.default_rng(3))
    np.testing.assert_array_equal(b.sample(np.array([5, 2, 5, 9, 2])), v)
    a.reset()
    assert len(a) == 0
    assert not np.array_equal(a.sample(np.array([5]))[0], v[0])
    assert np.all(FunctionalNoise(0.0, 3, np.random.default_rng(0)).sample(np.arange(4)) == 0)


@pytest.mark.parametrize("sigma, n_actions", [(-1.0, 4), (np.nan, 4), (1.0, 0)])
def test_bad_input(sigma: float, n_actions: int) -> None:
    with pytest.raises(ValueError, match="sigma|n_actions"):
        FunctionalNoise(sigma, n_actions, np.random.default_rng(0))
