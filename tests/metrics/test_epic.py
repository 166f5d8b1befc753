"""Exact EPIC: invariances, metric axioms, the state-only identity, and the closed form vs brute force."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reward_privacy import metrics


def _dists(rng: np.random.Generator, S: int, A: int) -> tuple[np.ndarray, np.ndarray]:
    dS, dA = rng.random(S) + 0.1, rng.random(A) + 0.1
    return dS / dS.sum(), dA / dA.sum()


def _shape(R3: np.ndarray, phi: np.ndarray, gamma: float) -> np.ndarray:
    return R3 + gamma * phi[None, None, :] - phi[:, None, None]


@pytest.mark.parametrize("shape", [(7,), (7, 3), (7, 3, 7)])
@pytest.mark.parametrize("custom", [False, True])
def test_positive_affine_and_negation(shape: tuple[int, ...], custom: bool) -> None:
    rng = np.random.default_rng(len(shape) + 10 * custom)
    R = rng.normal(size=shape)
    kw = {}
    if custom:
        kw["state_dist"], kw["action_dist"] = _dists(rng, 7, 3)
    kw["n_actions"] = 3
    assert metrics.epic(R, 2.5 * R + 4.0, gamma=0.9, **kw) == pytest.approx(0.0, abs=1e-7)
    assert metrics.epic(R, -R, gamma=0.9, **kw) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("custom", [False, True])
@pytest.mark.parametrize("base_shape", [(6,), (6, 4), (6, 4, 6)])
def test_potential_shaping_invariance(custom: bool, base_shape: tuple[int, ...]) -> None:
    rng = np.random.default_rng(3)
    S, A, gamma = 6, 4, 0.9
    R3 = metrics.lift(rng.normal(size=base_shape), S, A)
    phi = 3.0 * rng.normal(size=S)
    kw = {}
    if custom:
        kw["state_dist"], kw["action_dist"] = _dists(rng, S, A)
    shaped = _shape(R3, phi, gamma)
    assert metrics.epic(R3, shaped, gamma=gamma, **kw) == pytest.approx(0.0, abs=1e-7)
    # Pearson on the raw arrays is not shaping invariant: the shaping was large enough to matter.
    assert metrics.pearson(R3.ravel(), shaped.ravel()) < 0.9


def test_canonical_closed_form_equals_brute_force_expectation() -> None:
    rng = np.random.default_rng(5)
    S, A, gamma = 4, 3, 0.8
    R = rng.normal(size=(S, A, S))
    dS, dA = _dists(rng, S, A)
    C = metrics.canonicalize(R, gamma, dS, dA)
    # C(R)(s,a,s2) = R + E[gamma R(s2, A, S') - R(s, A, S') - gamma R(S, A, S')], literal triple sum
    brute = np.empty_like(R)
    for s in range(S):
        for a in range(A):
            for s2 in range(S):
                e = 0.0
                for x in range(S):  # S
                    for u in range(A):  # A
                        for y in range(S):  # S'
                            w = dS[x] * dA[u] * dS[y]
                            e += w * (gamma * R[s2, u, y] - R[s, u, y] - gamma * R[x, u, y])
                brute[s, a, s2] = R[s, a, s2] + e
    np.testing.assert_allclose(C, brute, atol=1e-12)
    np.testing.assert_allclose(metrics.canonicalize(C, gamma, dS, dA), C, atol=1e-12)  # idempotent


@pytest.mark.parametrize("gamma", [0.05, 0.5, 0.9, 0.99, 1.0])
@pytest.mark.parametrize("n_actions", [1, 4])
def test_state_rewards_equal_pearson_distance(gamma: float, n_actions: int) -> None:
    rng = np.random.default_rng(int(gamma * 100) + n_actions)
    S = 9
    r, r2 = rng.normal(size=S), rng.normal(size=S)
    rho = metrics.pearson(r, r2)
    e = metrics.epic(r, r2, gamma=gamma, n_actions=n_actions)
    assert e == pytest.approx(np.sqrt((1 - rho) / 2), abs=1e-12)
    # mixed shapes: an (S, A) reward that is constant over actions is the same state reward
    if n_actions > 1:
        r2_sa = np.repeat(r2[:, None], n_actions, axis=1)
        assert metrics.epic(r, r2_sa, gamma=gamma) == pytest.approx(e, abs=1e-12)
    # custom D_S: the weighted Pearson
    dS, dA = _dists(rng, S, n_actions)
    xc, yc = r - dS @ r, r2 - dS @ r2
    rho_w = (dS @ (xc * yc)) / np.sqrt((dS @ xc**2) * (dS @ yc**2))
    assert metrics.epic(r, r2, gamma=gamma, state_dist=dS, action_dist=dA) == pytest.approx(
        np.sqrt((1 - rho_w) / 2), abs=1e-12
    )


def test_state_reward_with_gamma_zero_is_nan() -> None:
    r = np.arange(5.0)
    assert np.isnan(metrics.epic(r, r[::-1], gamma=0.0))


reward_arrays = st.integers(0, 2**32 - 1).map(lambda s: np.random.default_rng(s).normal(size=(5, 2, 5)))


@settings(max_examples=60, deadline=None)
@given(reward_arrays, reward_arrays, reward_arrays, st.floats(0.1, 1.0))
def test_metric_axioms(ra: np.ndarray, rb: np.ndarray, rc: np.ndarray, gamma: float) -> None:
    rb_close = ra + 0.05 * rb  # a near pair, where the triangle inequality is tight-ish
    d_ab = metrics.epic(ra, rb, gamma=gamma)
    d_ba = metrics.epic(rb, ra, gamma=gamma)
    assert d_ab == pytest.approx(d_ba, abs=1e-12)
    for x, y, z in ((ra, rb, rc), (ra, rb_close, rc), (ra, rc, rb_close)):
        dxy, dyz, dxz = (metrics.epic(p, q, gamma=gamma) for p, q in ((x, y), (y, z), (x, z)))
        for d in (dxy, dyz, dxz):
            assert 0.0 <= d <= 1.0
        assert dxz <= dxy + dyz + 1e-12
    assert metrics.epic(ra, ra, gamma=gamma) == pytest.approx(0.0, abs=1e-7)


def test_bad_inputs_raise() -> None:
    with pytest.raises(ValueError, match="gamma"):
        metrics.epic(np.arange(3.0), np.arange(3.0), gamma=1.5)
    with pytest.raises(ValueError, match="rb"):
        metrics.epic(np.arange(3.0), np.arange(4.0))
    with pytest.raises(ValueError, match="state_dist"):
        metrics.epic(np.arange(3.0), np.arange(3.0)[::-1], state_dist=np.array([0.5, 0.5, 0.5]))
    with pytest.raises(ValueError, match="n_actions"):
        metrics.epic(np.zeros((3, 2)), np.zeros((3, 4)))


def test_pure_shaping_is_nan() -> None:
    rng = np.random.default_rng(8)
    phi = rng.normal(size=4)
    R3 = _shape(np.zeros((4, 2, 4)), phi, 0.9)
    assert np.isnan(metrics.epic(R3, rng.normal(size=(4, 2, 4)), gamma=0.9))
