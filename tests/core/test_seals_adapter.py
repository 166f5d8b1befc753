"""reward_privacy.seals_adapter.to_seals: imitation's MCE-IRL machinery agrees with our solvers on it."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_tabular_mdp
from imitation.algorithms import mce_irl
from seals.base_envs import TabularModelPOMDP

from reward_privacy import solvers
from reward_privacy.mdp import TabularMDP
from reward_privacy.seals_adapter import to_seals


@pytest.fixture
def mdp1(rng: np.random.Generator) -> TabularMDP:
    """Undiscounted, finite horizon, a non-degenerate start."""
    m = random_tabular_mdp(rng, n_states=7, n_actions=3, horizon=9, gamma=1.0, density=0.5)
    start = rng.random(7)
    return m.replace(start=start / start.sum())


def test_constructor_fields(mdp1: TabularMDP) -> None:
    X = mdp1.features("rbf50")
    env = to_seals(mdp1, X)
    assert isinstance(env, TabularModelPOMDP)
    np.testing.assert_array_equal(env.transition_matrix, mdp1.P)
    np.testing.assert_array_equal(env.reward_matrix, mdp1.reward)
    np.testing.assert_array_equal(env.initial_state_dist, mdp1.start)
    np.testing.assert_array_equal(env.observation_matrix, X)
    assert env.horizon == 9 and env.state_dim == 7 and env.action_dim == 3
    assert env.observation_space.shape == (50,)
    assert env.transition_matrix.flags.writeable  # a copy, not the MDP's read-only array
    np.testing.assert_array_equal(to_seals(mdp1).observation_matrix, np.eye(7))
    # Its gymnasium API: reset gives X[s0], step gives the pre-transition state's reward.
    obs, _ = env.reset(seed=0)
    s0 = env.state
    np.testing.assert_array_equal(obs, X[s0])
    _, r, _, _, info = env.step(1)
    assert r == mdp1.reward[s0] and info["old_state"] == s0


def test_errors(mdp1: TabularMDP) -> None:
    with pytest.raises(ValueError, match="^horizon: None"):
        to_seals(mdp1.replace(horizon=None, gamma=0.9))
    assert to_seals(mdp1.replace(horizon=None, gamma=0.9), horizon=4).horizon == 4
    with pytest.raises(ValueError, match="^observation_matrix:"):
        to_seals(mdp1, np.ones((3, 2)))
    with pytest.raises(ValueError, match="^horizon:"):
        to_seals(mdp1, horizon=0)


@pytest.mark.parametrize("gamma", [1.0, 0.9])
def test_mce_partition_matches_soft_vi(mdp1: TabularMDP, gamma: float) -> None:
    m = mdp1.replace(gamma=gamma)
    env = to_seals(m)
    V, Q, pi = mce_irl.mce_partition_fh(env, reward=m.reward, discount=gamma)
    ours = solvers.soft_vi(m, inverse_temperature=1.0, return_q=True)
    np.testing.assert_allclose(V, ours.V, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(Q, ours.Q, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(pi, ours.policy, rtol=1e-10, atol=1e-14)


@pytest.mark.parametrize("gamma", [1.0, 0.9])
def test_mce_occupancy_matches_ours(rng: np.random.Generator, mdp1: TabularMDP, gamma: float) -> None:
    """imitation sums H+1 terms (d_0..d_H); ours H terms: Dcum - gamma^H D[H] == occupancy.state."""
    m = mdp1.replace(gamma=gamma)
    H, S = m.horizon, m.n_states
    env = to_seals(m)
    pi = rng.random((H, S, 3)) + 0.05
    pi /= pi.sum(-1, keepdims=True)  # a given time-varying policy, not soft-optimal
    D, Dcum = mce_irl.mce_occupancy_measures(env, pi=pi, discount=gamma)
    assert D.shape == (H + 1, S)
    occ = solvers.occupancy(m, pi, stationary=False)
    np.testing.assert_allclose(Dcum - gamma**H * D[H], occ.state, rtol=1e-12, atol=1e-13)
    assert Dcum.sum() == pytest.approx(solvers.total_mass(gamma, H + 1), rel=1e-12)
    # Per-t marginals: d_t read off our prefix occupancies equals imitation's D[t].
    prev = np.zeros(S)
    for t in range(H):
        cum = solvers.occupancy(m.replace(horizon=t + 1), pi[: t + 1], stationary=False).state
        np.testing.assert_allclose((cum - prev) / gamma**t, D[t], atol=1e-12)
        prev = cum


def test_imitation_pi_none_plans_undiscounted(mdp1: TabularMDP) -> None:
    """The documented quirk (metrics.md 4.3 item 1): with pi=None imitation plans with discount 1."""
    m = mdp1.replace(gamma=0.9)
    env = to_seals(m)
    _, Dcum = mce_irl.mce_occupancy_measures(env, reward=m.reward, discount=0.9)
    pi_undisc = solvers.soft_vi(m.replace(gamma=1.0)).policy
    pi_disc = solvers.soft_vi(m).policy
    H = m.horizon
    D_H = mce_irl.mce_occupancy_measures(env, pi=pi_undisc, discount=0.9)[0][H]
    expected = solvers.occupancy(m, pi_undisc).state + 0.9**H * D_H
    np.testing.assert_allclose(Dcum, expected, rtol=1e-12)
    assert not np.allclose(solvers.occupancy(m, pi_disc).state, solvers.occupancy(m, pi_undisc).state)


@pytest.mark.filterwarnings("ignore:Converting a tensor with requires_grad:UserWarning")
def test_mceirl_runs_and_fits(mdp1: TabularMDP, tmp_path) -> None:
    """imitation's MCEIRL trains on the adapter: a linear one-hot reward fits realisable demonstrations."""
    import torch
    from imitation.rewards.reward_nets import BasicRewardNet

    env = to_seals(mdp1)  # one-hot observations
    _, demo = mce_irl.mce_occupancy_measures(env, reward=mdp1.reward, discount=1.0)  # H+1 terms
    with torch.random.fork_rng():
        torch.manual_seed(0)
        net = BasicRewardNet(env.observation_space, env.action_space, hid_sizes=[], use_action=False,
                             use_next_state=False, use_done=False)
        # imitation's logger: nothing to stdout, its folder under tmp_path.
        from imitation.util import logger as imit_logger

        algo = mce_irl.MCEIRL(demo, env, net, rng=np.random.default_rng(0), optimizer_kwargs={"lr": 0.1},
                              linf_eps=1e-4, custom_logger=imit_logger.configure(str(tmp_path), format_strs=[]))
        _, start_visits = mce_irl.mce_occupancy_measures(env, reward=np.zeros(7), discount=1.0)
        visits = algo.train(max_iter=600)
    gap0 = np.abs(start_visits - demo).max()
    gap = np.abs(visits - demo).max()
    assert gap < 1e-2 * gap0, (gap0, gap)
