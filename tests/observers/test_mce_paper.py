"""mce_paper (batched torch) against imitation's MCEIRL, against single runs, and against mce_exact."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from scipy import stats

from reward_privacy import metrics, solvers
from reward_privacy.observers import mce_exact, mce_imitation, mce_paper, observe

from .helpers import meir, random_mdp


def test_torch_soft_occupancy_matches_numpy_solvers() -> None:
    mdp = random_mdp(0, n_states=7, n_actions=3, horizon=15, gamma=0.9)
    R = np.random.default_rng(1).normal(size=(3, 7))
    D = mce_paper.torch_soft_occupancy(
        torch.as_tensor(np.array(mdp.P)), torch.as_tensor(np.array(mdp.start)), torch.as_tensor(R), mdp.gamma, 15
    ).numpy()
    pi = solvers.soft_vi(mdp, R).policy  # (3, H, S, A)
    occ_h = solvers.occupancy(mdp, pi, stationary=False).state
    # H+1 terms: the H-term occupancy plus gamma^H d_H, d_H = d_{H-1} P_pi
    d_last = np.stack([solvers.occupancy(mdp.replace(horizon=16, gamma=1.0), np.concatenate([p, p[-1:]])).state
                       - solvers.occupancy(mdp.replace(gamma=1.0), p).state for p in pi])
    np.testing.assert_allclose(D, occ_h + 0.9**15 * d_last, atol=1e-12)
    D_h = mce_paper.torch_soft_occupancy(
        torch.as_tensor(np.array(mdp.P)), torch.as_tensor(np.array(mdp.start)), torch.as_tensor(R), mdp.gamma, 15,
        terms=15,
    ).numpy()
    np.testing.assert_allclose(D_h, occ_h, atol=1e-12)


def test_upstream_imitation_drops_the_discount_and_our_patch_restores_it() -> None:
    from imitation.algorithms import mce_irl

    mdp = random_mdp(2, n_states=6, n_actions=3, horizon=20, gamma=0.8)
    env = mce_imitation.make_env(mdp)
    r = 3.0 * mdp.reward
    pi_disc = mce_irl.mce_partition_fh(env, reward=r, discount=0.8)[2]
    pi_undisc = mce_irl.mce_partition_fh(env, reward=r, discount=1.0)[2]
    _, with_disc = mce_irl.mce_occupancy_measures(env, pi=pi_disc, discount=0.8)
    _, with_undisc = mce_irl.mce_occupancy_measures(env, pi=pi_undisc, discount=0.8)
    _, upstream = mce_irl.mce_occupancy_measures(env, reward=r, discount=0.8)
    # Upstream bug (imitation 1.0.1 and HEAD): the soft-optimal policy is planned with discount 1.
    np.testing.assert_allclose(upstream, with_undisc, atol=1e-12)
    assert np.max(np.abs(upstream - with_disc)) > 1e-3
    with mce_imitation.fixed_discount():
        _, patched = mce_irl.mce_occupancy_measures(env, reward=r, discount=0.8)
    np.testing.assert_allclose(patched, with_disc, atol=1e-12)
    _, restored = mce_irl.mce_occupancy_measures(env, reward=r, discount=0.8)
    np.testing.assert_allclose(restored, upstream, atol=0)


@pytest.mark.parametrize(("seed", "dtype"), [(1, "float64"), (1, "float32"), (3, "float64")])
def test_same_init_agrees_with_imitation(seed: int, dtype: str) -> None:
    mdp = random_mdp(seed, n_states=9, n_actions=3, horizon=40, gamma=0.8)
    demo = meir(mdp, 0.6).state_occupancy
    r_im, _, diag = mce_imitation.train(mdp, demo, seed=seed, dtype=dtype)
    net0 = mce_imitation.make_reward_net(mce_imitation.make_env(mdp), seed, dtype=dtype)
    init = mce_paper.params_from_state_dicts([net0.state_dict()])
    fit = mce_paper.fit_batch_info(mdp, demo[None], [0], init=init)
    assert fit.n_iter[0] == diag["n_iter"] and fit.converged[0]
    np.testing.assert_allclose(fit.rewards[0], r_im, atol=1e-4)
    # without the discount fix imitation learns something else (the fix matters here)
    r_up, _, _ = mce_imitation.train(mdp, demo, seed=seed, dtype=dtype, discount_fix=False)
    assert np.max(np.abs(r_up - r_im)) > 1e-3


def test_fit_batch_equals_single_runs() -> None:
    mdp = random_mdp(4, n_states=10, n_actions=3, horizon=40, gamma=0.85)
    fracs = [0.2, 0.5, 0.8, 0.95]
    occ = np.stack([meir(mdp, f).state_occupancy for f in fracs])
    seeds = [0, 1, 2, 3]
    batch = mce_paper.fit_batch_info(mdp, occ, seeds, max_iter=300)
    assert len(set(batch.n_iter.tolist())) > 1  # runs stopped at different iterations
    for b in range(4):
        single = mce_paper.fit_batch_info(mdp, occ[b : b + 1], [seeds[b]], max_iter=300)
        assert single.n_iter[0] == batch.n_iter[b]
        np.testing.assert_allclose(single.rewards[0], batch.rewards[b], rtol=0, atol=1e-10)
    again = mce_paper.fit_batch(mdp, occ, seeds, max_iter=300)
    assert np.array_equal(again, batch.rewards)  # same inputs, same bytes
    other = mce_paper.fit_batch(mdp, occ[:1], [7], max_iter=300)
    assert not np.allclose(other[0], batch.rewards[0])  # the seed sets the initialisation


def test_mce_paper_and_mce_exact_agree_on_easy_cases() -> None:
    for seed in (5, 6):
        mdp = random_mdp(seed, n_states=12, n_actions=3, horizon=60, gamma=0.85)
        demo = meir(mdp, 0.7).state_occupancy
        rp = observe("mce_paper", mdp, state_occupancy=demo, seed=seed)
        re = observe("mce_exact", mdp, state_occupancy=demo)
        assert rp.diagnostics["converged"]
        assert np.sign(metrics.pearson(mdp.reward, rp.reward)) == np.sign(metrics.pearson(mdp.reward, re.reward)) == 1
        assert metrics.pearson(rp.reward, re.reward) > 0.99
        assert stats.spearmanr(rp.reward, re.reward)[0] > 0.95


def test_observe_from_trajectories_and_errors() -> None:
    from reward_privacy import rollout

    mdp = random_mdp(8, n_states=6, n_actions=2, horizon=20)
    m = meir(mdp, 0.5)
    traj = rollout.sample_trajectories(mdp, m.policy, 10, np.random.default_rng(0))
    res = observe("mce_paper", mdp, trajectories=traj, seed=0, max_iter=50)
    direct = observe("mce_paper", mdp, state_occupancy=rollout.empirical_occupancy(mdp, traj), seed=0, max_iter=50)
    assert np.array_equal(res.reward, direct.reward)
    with pytest.raises(ValueError, match="exactly one"):
        observe("mce_paper", mdp, seed=0)
    with pytest.raises(ValueError, match="observer"):
        observe("mce_nope", mdp, state_occupancy=m.state_occupancy)
    with pytest.raises(ValueError, match="params"):
        observe("mce_paper", mdp, state_occupancy=m.state_occupancy, learning_rate=0.1)
    with pytest.raises(ValueError, match="seeds"):
        mce_paper.fit_batch(mdp, np.stack([m.state_occupancy] * 2), [0])


def test_registry_dispatches_iq_learn_lazily() -> None:
    from reward_privacy import rollout

    mdp = random_mdp(9, n_states=6, n_actions=2, horizon=10)
    traj = rollout.sample_trajectories(mdp, meir(mdp, 0.5).policy, 3, np.random.default_rng(0))
    res = observe("iq_learn", mdp, trajectories=traj, seed=0, n_updates=5)
    assert res.name == "iq_learn" and res.reward.shape == (6, 2) and res.state_reward.shape == (6,)
    with pytest.raises(ValueError, match="trajectories"):
        observe("iq_learn", mdp, state_occupancy=np.ones(6))


def test_fit_many_is_bit_identical_to_one_call_per_batch_on_grid_worlds() -> None:
    """Several policy files fitted as one batch give each run exactly the bits of its own call, runs
    leaving the batch at different iterations included (a loose L-inf stop ends some fits early)."""
    from reward_privacy import envs

    mdp = envs.make("frozen_lake_5x5", 3)
    assert mce_paper.batch_independent(mdp)
    rng = np.random.default_rng(0)
    occs = [np.stack([solvers.solve(mdp, inverse_temperature=float(b)).state_occupancy for b in rng.uniform(0.2, 5, n)])
            for n in (3, 1, 4)]
    seeds = [[7] * 3, [8], [9, 9, 10, 11]]
    params = {"max_iter": 60, "linf_eps": 0.02}
    many = mce_paper.fit_many(mdp, occs, seeds, **params)
    alone = [mce_paper.fit_batch_info(mdp, o, s, **params) for o, s in zip(occs, seeds)]
    assert len(set(np.concatenate([f.n_iter for f in alone]).tolist())) > 1  # some runs stopped early
    for a, b in zip(alone, many, strict=True):
        for field in ("rewards", "n_iter", "converged", "linf", "grad_norm"):
            np.testing.assert_array_equal(getattr(a, field), getattr(b, field))


def test_fit_many_fits_a_dense_mdp_one_batch_at_a_time() -> None:
    """A dense P (BLAS products over the batch) is not batch-independent: fit_many then calls
    fit_batch_info per batch, so the results are those calls' exactly; bad seeds name the field."""
    from reward_privacy import envs

    mdp = envs.make("random_mdp", 9)  # about 21 successors per (s, a): the BLAS kernel
    assert not mce_paper.batch_independent(mdp)
    occs = [solvers.solve(mdp, inverse_temperature=b).state_occupancy[None, :] for b in (0.5, 2.0)]
    many = mce_paper.fit_many(mdp, occs, [[1], [2]], max_iter=20)
    for o, s, f in zip(occs, ([1], [2]), many):
        np.testing.assert_array_equal(f.rewards, mce_paper.fit_batch_info(mdp, o, s, max_iter=20).rewards)
    with pytest.raises(ValueError, match="seeds"):
        mce_paper.fit_many(mdp, occs, [[1]], max_iter=2)


@pytest.mark.parametrize("env, seed", [("frozen_lake_5x5", 3), ("random_mdp", 9)])
def test_fit_many_fits_a_repeated_batch_once(env: str, seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """A batch equal to an earlier one (occupancies and seeds) is not trained again, on a batch-independent
    grid world and on a dense P alike; every batch still gets the bits of its own call, as its own array;
    a batch differing only in its seeds is trained."""
    from reward_privacy import envs

    mdp = envs.make(env, seed)
    occ = np.stack([solvers.solve(mdp, inverse_temperature=b).state_occupancy for b in (0.5, 2.0)])
    other = solvers.solve(mdp, inverse_temperature=1.0).state_occupancy[None, :]
    occs, seeds = [occ, other, occ.copy(), occ], [[1, 2], [3], [1, 2], [1, 5]]
    params = {"max_iter": 15}
    alone = [mce_paper.fit_batch_info(mdp, o, s, **params) for o, s in zip(occs, seeds)]
    trained = []
    real = mce_paper.fit_batch_info

    def counting(mdp_, o, s, **kw):
        trained.append(len(s))
        return real(mdp_, o, s, **kw)

    monkeypatch.setattr(mce_paper, "fit_batch_info", counting)
    many = mce_paper.fit_many(mdp, occs, seeds, **params)
    assert sum(trained) == 5  # [1, 2], [3] and [1, 5]: the repeat of [1, 2] is not trained
    for a, b in zip(alone, many, strict=True):
        for field in ("rewards", "n_iter", "converged", "linf", "grad_norm"):
            np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    assert not np.shares_memory(many[0].rewards, many[2].rewards)


def test_torch_bmm_rounds_a_batch_of_one_differently_and_no_other() -> None:
    """Pins the torch behaviour fit_many works around: the reward net's forward pass gives every row the
    same bits in any batch of two or more runs, while a batch of one (bmm of a single matrix) rounds its
    output differently; fit_many therefore gives a group's last running run a forward pass of its own."""
    from reward_privacy import envs

    mdp = envs.make("frozen_lake_5x5", 3)
    phi = torch.as_tensor(mdp.features(mce_paper.DEFAULTS["features"]), dtype=torch.float64)
    p = mce_paper.init_params(phi.shape[1], mce_paper.DEFAULTS["hidden"], list(range(44)))
    r, h = mce_paper._forward(p, phi)
    for lo, hi in ((0, 2), (5, 8), (3, 14), (0, 44)):
        rs, hs = mce_paper._forward({k: x[lo:hi].contiguous() for k, x in p.items()}, phi)
        assert torch.equal(rs, r[lo:hi]) and torch.equal(hs, h[lo:hi])
    ones = [mce_paper._forward({k: x[i:i + 1].contiguous() for k, x in p.items()}, phi)[0] for i in range(4)]
    assert not all(torch.equal(o[0], r[i]) for i, o in enumerate(ones))  # torch's quirk, still present
    assert max(float((o[0] - r[i]).abs().max()) for i, o in enumerate(ones)) < 1e-12  # round-off only


@pytest.mark.parametrize("env, seed", [("four_rooms_9x9", 11), ("random_mdp", 9), ("frozen_lake_5x5", 0)])
def test_compiled_adam_and_relu_passes_give_torch_ops_bits(env: str, seed: int,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """The fit with Adam and the net's bias + ReLU and ReLU gradient as compiled passes equals, bit for
    bit, the fit with torch's ops, on a grid world whose far RBF features are subnormal (flushed inside
    the fit), on a dense P and with runs leaving the batch early: a speed change that keeps the tables."""
    from reward_privacy import _torch_adam, envs

    if not _torch_adam.available():
        pytest.skip("torch CPU kernels without FMA: the fit keeps torch's ops")
    mdp = envs.make(env, seed)
    occ = np.stack([solvers.solve(mdp, inverse_temperature=b).state_occupancy for b in (0.3, 1.0, 4.0)])
    params = {"max_iter": 40, "linf_eps": 0.05}
    fits = {}
    for fused in (True, False):
        monkeypatch.setattr(mce_paper, "FUSED_ADAM", fused)
        monkeypatch.setattr(mce_paper, "FUSED_ELEMENTWISE", fused)
        fits[fused] = mce_paper.fit_batch_info(mdp, occ, [seed, seed + 1, seed + 2], **params)
    for field in ("rewards", "n_iter", "converged", "linf", "grad_norm"):
        np.testing.assert_array_equal(getattr(fits[True], field), getattr(fits[False], field))
    assert fits[True].n_iter.max() >= 10  # the passes ran on many iterations


def test_bias_relu_and_relu_grad_equal_torch_ops_on_special_values(rng) -> None:
    """The compiled passes against torch's ops entry by entry, NaN, signed zeros and subnormals included
    (zeros compared by value: their sign may differ, which no later product can show)."""
    from reward_privacy.observers._mce_kernel import bias_relu, relu_grad

    pre = rng.normal(size=(3, 7, 16)) * 10.0 ** rng.integers(-310, 2, (3, 7, 16))
    pre[0, 0, :4] = [np.nan, -0.0, 0.0, -np.inf]
    b1 = rng.normal(size=(3, 16))
    b1[1, :3] = [0.0, -0.0, np.nan]
    ref = torch.tensor(pre).add_(torch.tensor(b1)[:, None, :]).relu_().numpy()
    h = pre.copy()
    bias_relu(h, b1)
    np.testing.assert_array_equal(h, ref)  # NaN == NaN here, -0.0 == 0.0
    w, W2 = rng.normal(size=(3, 7)), rng.normal(size=(3, 1, 16))
    w[2, 1] = np.nan
    out = np.empty_like(h)
    relu_grad(w, W2, h, out)
    ref_g = (torch.tensor(w)[:, :, None] * torch.tensor(W2)).mul_(torch.tensor(h) > 0).numpy()
    np.testing.assert_array_equal(out, ref_g)
