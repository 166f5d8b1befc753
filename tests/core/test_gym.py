"""reward_privacy.gym.TabularEnv: gymnasium API, episode semantics, and sampled visitation vs the exact one."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from conftest import random_tabular_mdp
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env

from reward_privacy import solvers
from reward_privacy.gym import TabularEnv
from reward_privacy.mdp import TabularMDP


def _check(env: TabularEnv) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any checker warning fails the test ...
        # ... except this one, about envs built without gymnasium.make (no registry spec).
        warnings.filterwarnings("ignore", message=".*not having a spec.*")
        check_env(env)


@pytest.mark.parametrize("features", [None, "rbf50", "onehot"])
def test_check_env(small_mdp: TabularMDP, features: str | None) -> None:
    X = None if features is None else small_mdp.features(features)
    env = TabularEnv(small_mdp, X)
    _check(env)
    if X is None:
        assert env.observation_space == spaces.Discrete(small_mdp.n_states)
    else:
        assert env.observation_space.shape == (X.shape[1],)
        assert env.observation_space.dtype == np.float32
    assert env.action_space == spaces.Discrete(small_mdp.n_actions)


def test_sb3_env_checker(small_mdp: TabularMDP) -> None:
    from stable_baselines3.common.env_checker import check_env as sb3_check

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check(TabularEnv(small_mdp), warn=True)
        sb3_check(TabularEnv(small_mdp, small_mdp.features("rbf50")), warn=True)


def test_episode_semantics(rng: np.random.Generator) -> None:
    """Reward of the pre-transition state and action; truncated (not terminated) exactly at step H."""
    m = random_tabular_mdp(rng, n_states=6, n_actions=3, horizon=7, state_reward=False)
    X = m.features("rbf50")
    env = TabularEnv(m, X)
    obs, info = env.reset(seed=5)
    np.testing.assert_array_equal(obs, X[info["state"]].astype(np.float32))
    assert info["t"] == 0
    for t in range(7):
        s = env.state
        a = int(rng.integers(3))
        obs, r, term, trunc, info = env.step(a)
        assert r == m.reward[s, a]
        assert not term
        assert trunc == (t == 6)
        assert info["t"] == t + 1 and env.state == info["state"]
        np.testing.assert_array_equal(obs, X[info["state"]].astype(np.float32))
        assert m.P[s, a, info["state"]] > 0  # only possible successors are drawn
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(0)
    env.reset()
    with pytest.raises(ValueError, match="^action:"):
        env.step(3)
    with pytest.raises(RuntimeError, match="reset"):
        TabularEnv(m).step(0)
    obs, info = env.reset(options={"state": 4})
    assert info["state"] == 4


def test_seeding_is_reproducible(small_mdp: TabularMDP) -> None:
    def run(seed: int) -> list[int]:
        env = TabularEnv(small_mdp)
        out = [env.reset(seed=seed)[0]]
        for _ in range(3):
            for t in range(small_mdp.horizon):
                out.append(env.step(t % small_mdp.n_actions)[0])
            out.append(env.reset()[0])
        return out

    assert run(11) == run(11)
    assert run(11) != run(12)


def test_horizon_override_and_errors(small_mdp: TabularMDP) -> None:
    env = TabularEnv(small_mdp, horizon=3)
    env.reset(seed=0)
    assert [env.step(0)[3] for _ in range(3)] == [False, False, True]
    inf = TabularEnv(small_mdp.replace(horizon=None, gamma=0.5))
    inf.reset(seed=0)
    assert not any(inf.step(1)[3] for _ in range(100))  # no truncation without a horizon
    with pytest.raises(ValueError, match="^horizon:"):
        TabularEnv(small_mdp, horizon=0)
    with pytest.raises(ValueError, match="^observation_matrix:"):
        TabularEnv(small_mdp, np.ones((small_mdp.n_states + 1, 2)))
    with pytest.raises(ValueError, match="^mdp:"):
        TabularEnv("frozen_lake")  # type: ignore[arg-type]


def test_empirical_visitation_matches_occupancy(rng: np.random.Generator) -> None:
    """20k episodes: per-t state frequencies, the discounted occupancy and the return agree with the exact
    finite-horizon quantities within 5 standard errors."""
    S, A, H, N = 5, 3, 4, 20_000
    m = random_tabular_mdp(rng, n_states=S, n_actions=A, horizon=H, gamma=0.8, density=0.6, state_reward=False)
    m = m.replace(start=np.array([0.5, 0.2, 0.3, 0.0, 0.0]))
    pi = solvers.soft_vi(m, inverse_temperature=2.0).policy  # time-varying, (H, S, A)
    pi_cdf = np.cumsum(pi, axis=-1)
    pi_cdf[..., -1] = np.inf
    u = rng.random((N, H))  # action draws, from the test's own generator
    env = TabularEnv(m)
    env.reset(seed=123)
    gam = m.gamma ** np.arange(H)
    visits = np.zeros((N, H), dtype=np.int64)  # s_t of episode n
    acts = np.zeros((N, H), dtype=np.int64)
    rets = np.zeros(N)
    for n in range(N):
        s = env.reset()[0]
        for t in range(H):
            a = int(np.searchsorted(pi_cdf[t, s], u[n, t], side="right"))
            visits[n, t], acts[n, t] = s, a
            s, r, _, trunc, _ = env.step(a)
            rets[n] += gam[t] * r
        assert trunc
    # Per-t marginals d_t(s), exact from occupancies of the horizon prefixes.
    prev = np.zeros(S)
    for t in range(H):
        cum = solvers.occupancy(m.replace(horizon=t + 1), pi[: t + 1], stationary=False).state
        d_t = (cum - prev) / gam[t]
        prev = cum
        p_hat = np.bincount(visits[:, t], minlength=S) / N
        se = np.sqrt(d_t * (1 - d_t) / N)
        assert np.all(np.abs(p_hat - d_t) <= 5 * se + 1e-12), (t, p_hat, d_t)
    # The discounted occupancy rho_s and rho_sa: per-episode discounted counts, 5 SE of their mean.
    occ = solvers.occupancy(m, pi)
    onehot = np.zeros((N, H, S * A))
    np.put_along_axis(onehot, (visits * A + acts)[..., None], 1.0, axis=-1)
    x_sa = np.einsum("t,ntk->nk", gam, onehot)  # (N, S*A)
    x_s = x_sa.reshape(N, S, A).sum(-1)
    for x, exact in ((x_s, occ.state), (x_sa, occ.state_action.reshape(-1))):
        se = x.std(axis=0, ddof=1) / np.sqrt(N)
        assert np.all(np.abs(x.mean(0) - exact) <= 5 * se + 1e-12)
    assert x_s.sum(1).mean() == pytest.approx(solvers.total_mass(m.gamma, H), rel=1e-12)
    # Never-visited states (start 0 and no inflow) have exactly zero occupancy both ways.
    assert np.all((x_s.mean(0) > 0) | (occ.state < 1e-3))
    E = solvers.expected_return(occ.state_action, m.reward_sa)
    assert abs(rets.mean() - E) <= 5 * rets.std(ddof=1) / np.sqrt(N)
