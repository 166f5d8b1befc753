"""Batched DQFN: checked against SB3's DQN (train step, schedule), the noise against FunctionalNoise,
run independence within a batch, and learning at sigma 0."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from stable_baselines3 import DQN
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import configure
from stable_baselines3.common.type_aliases import ReplayBufferSamples

from reward_privacy import _torch_adam, envs, solvers
from reward_privacy.baselines import dqfn
from reward_privacy.baselines import dqfn_batched as db
from reward_privacy.baselines.gp_noise import FunctionalNoise
from reward_privacy.gym import TabularEnv

from conftest import random_tabular_mdp

# test_dqfn.py's short learning budget (the paper's run is 2e5 steps; see benchmarks/bench_learned.py)
SHORT = dict(
    total_timesteps=30_000, learning_starts=2_000, target_update_interval=2_000, gamma=0.9,
    learning_rate=5e-4, train_horizon=20, exploration_fraction=0.3, curve_every=3_000,
)
TINY = dict(total_timesteps=1_200, learning_starts=300, target_update_interval=200, train_horizon=25, curve_every=400)


def _sb3_theta(model: DQN) -> torch.Tensor:
    lins = [m for m in model.q_net.q_net if isinstance(m, torch.nn.Linear)]
    return db.BatchedQNet.flatten_modules(lins)


def test_noise_equals_functional_noise_per_run() -> None:
    S, A, seeds, sigmas = 13, 3, [5, 6, 7], [0.7, 0.0, 2.5]
    bn = db.BatchedFunctionalNoise(sigmas, A, S, [np.random.default_rng([s, 1]) for s in seeds])
    ref = [FunctionalNoise(sg, A, np.random.default_rng([s, 1])) for s, sg in zip(seeds, sigmas)]
    draw = np.random.default_rng(0)
    for it in range(40):
        if it % 9 == 8:
            bn.reset()
            for r in ref:
                r.reset()
        n = int(draw.integers(1, 12))
        st = draw.integers(0, S, size=(3, n))
        out = bn.sample(st)
        assert out.shape == (3, n, A)
        for b in range(3):
            assert out[b].tobytes() == ref[b].sample(st[b]).tobytes()  # same floats, same draw order
    assert np.all(out[1] == 0.0)  # sigma 0: zeros


def test_init_is_sb3s_initial_q_net() -> None:
    mdp = envs.make("frozen_lake", 0, size=5)
    X = mdp.features("rbf50")
    theta = db.BatchedQNet.init_theta([3, 11], (50, 64, 64, 4))
    with torch.random.fork_rng(devices=[]):
        for b, seed in enumerate([3, 11]):
            model = DQN("MlpPolicy", TabularEnv(mdp, X), seed=seed, device="cpu", learning_starts=10)
            assert torch.equal(theta[b], _sb3_theta(model))


def test_td_updates_match_sb3_train() -> None:
    """From SB3's initial weights and a fixed minibatch sequence, 6 batched steps (with a target copy
    after 3) give SB3's parameters (dqfn.NoisyDQN.train: plain DQN at sigma 0, noisy at sigma > 0)."""
    mdp = random_tabular_mdp(np.random.default_rng(2), n_states=9, n_actions=3, horizon=25)
    X = mdp.features("rbf50")
    X32 = X.astype(np.float32)
    seeds, sigmas, n, steps = [0, 1, 2], [0.0, 1.5, 0.4], 32, 6
    data = np.random.default_rng(9)
    batches = [(data.integers(0, 9, (3, n)), data.integers(0, 3, (3, n)),
                data.uniform(-1, 1, (3, n)).astype(np.float32), data.integers(0, 9, (3, n))) for _ in range(steps)]
    models = []
    with torch.random.fork_rng(devices=[]):
        for b, (seed, sg) in enumerate(zip(seeds, sigmas)):
            m = dqfn.NoisyDQN("MlpPolicy", TabularEnv(mdp, X), noise=FunctionalNoise(sg, 3, np.random.default_rng([seed, 1])),
                              features=X, seed=seed, device="cpu", learning_rate=1e-3, gamma=0.99, max_grad_norm=10.0,
                              learning_starts=10)
            m.set_logger(configure(None, []))
            it = iter(batches)

            def sample(batch_size, env=None, _b=b, _it=it):  # the fixed minibatch of run _b
                s, a, r, s2 = next(_it)
                t = torch.as_tensor
                return ReplayBufferSamples(t(X32[s[_b]]), t(a[_b][:, None]), t(X32[s2[_b]]),
                                           torch.zeros(n, 1), t(r[_b][:, None]))

            m.replay_buffer.sample = sample
            models.append(m)
        theta0 = torch.stack([_sb3_theta(m) for m in models])
        q = db.BatchedQNet(theta0, (50, 64, 64, 3), X32)
        adam = db.BatchedAdam(q.theta, 1e-3)
        target = q.q_all.clone()
        bn = db.BatchedFunctionalNoise(sigmas, 3, 9, [np.random.default_rng([s, 1]) for s in seeds])
        for k, (s, a, r, s2) in enumerate(batches):
            if k == 3:
                target = q.q_all.clone()
                for m in models:
                    m.q_net_target.load_state_dict(m.q_net.state_dict())
            nz = torch.from_numpy(bn.sample(np.concatenate([s2, s], axis=1)).astype(np.float32))
            loss = db.td_update(q, adam, target, s, a, r, s2, nz[:, n:], nz[:, :n], gamma=0.99, max_grad_norm=10.0)
            for m in models:
                m.train(gradient_steps=1, batch_size=n)
            sb3 = torch.stack([_sb3_theta(m) for m in models])
            assert torch.max(torch.abs(q.theta - sb3)).item() < 1e-6, k
            assert loss.shape == (3,) and torch.all(loss > 0)
    assert torch.max(torch.abs(q.theta - theta0)).item() > 5e-3  # the parameters did move
    # The greedy table is argmax of the network on every state's features.
    with torch.no_grad():
        qs = torch.stack([m.q_net(torch.as_tensor(X32)) for m in models])
    np.testing.assert_array_equal(q.greedy, qs.argmax(dim=2).numpy())


def test_gradient_clipping_per_run_matches_sb3() -> None:
    """Large weights force the clip (global norm 10) in run 0 only; run 1 is untouched by it."""
    mdp = random_tabular_mdp(np.random.default_rng(4), n_states=6, n_actions=2, horizon=10)
    X32 = mdp.features("rbf50").astype(np.float32)
    theta0 = db.BatchedQNet.init_theta([0, 1], (50, 64, 64, 2))
    theta0[0] *= 8.0
    s = np.tile(np.arange(6), (2, 2))[:, :12]
    a, s2 = s % 2, (s + 1) % 6
    r = np.stack([np.full(12, 1e3), np.full(12, 0.1)]).astype(np.float32)
    q = db.BatchedQNet(theta0.clone(), (50, 64, 64, 2), X32)
    db.td_update(q, db.BatchedAdam(q.theta, 1e-4), q.q_all.clone(), s, a, r, s2, None, None,
                 gamma=0.99, max_grad_norm=10.0)
    for b in range(2):  # reference: torch autograd + clip_grad_norm_ + torch.optim.Adam, run b alone
        net = torch.nn.Sequential(torch.nn.Linear(50, 64), torch.nn.ReLU(), torch.nn.Linear(64, 64),
                                  torch.nn.ReLU(), torch.nn.Linear(64, 2))
        lins = [net[0], net[2], net[4]]
        with torch.no_grad():
            for (W, c), lin in zip(db.BatchedQNet(theta0[b : b + 1], (50, 64, 64, 2), X32).layers(), lins):
                lin.weight.copy_(W[0].T)
                lin.bias.copy_(c[0, 0])
            tgt = torch.as_tensor(r[b]) + 0.99 * net(torch.as_tensor(X32[s2[b]])).max(dim=1).values
        opt = torch.optim.Adam(net.parameters(), lr=1e-4)
        cur = net(torch.as_tensor(X32[s[b]])).gather(1, torch.as_tensor(a[b])[:, None]).squeeze(1)
        torch.nn.functional.smooth_l1_loss(cur, tgt).backward()
        norm = torch.nn.utils.clip_grad_norm_(net.parameters(), 10.0)
        assert (norm.item() > 10.0) == (b == 0)
        opt.step()
        torch.testing.assert_close(q.theta[b], db.BatchedQNet.flatten_modules(lins), atol=1e-6, rtol=0)


@pytest.mark.parametrize("fused", [True, False])
def test_batched_adam_is_torch_adam_per_row(fused: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    """Bitwise torch.optim.Adam per row, with the compiled float32 passes and with torch's ops; one row's
    gradients are so small that its second moments are subnormal floats."""
    monkeypatch.setattr(db, "FUSED_ADAM", fused)
    g = torch.Generator().manual_seed(0)
    theta = torch.randn(4, 40, generator=g)
    ref = [theta[b].clone().requires_grad_(True) for b in range(4)]
    opts = [torch.optim.Adam([p], lr=1e-3) for p in ref]  # SB3's optimizer: torch Adam, defaults
    adam = db.BatchedAdam(theta, 1e-3)
    assert adam._fused == (fused and _torch_adam.available())
    for _ in range(5):
        grad = torch.randn(4, 40, generator=g) * torch.tensor([[1.0], [1e-6], [1e3], [1e-20]])
        adam.step(grad)
        for b in range(3):
            ref[b].grad = grad[b].clone()
            opts[b].step()
    assert 0 < float(adam.v[3].abs().max()) < torch.finfo(torch.float32).tiny  # subnormal moments
    for b in range(4):
        assert torch.equal(theta[b], ref[b].detach())  # bitwise


def test_schedule_matches_sb3_learn() -> None:
    """Exploration rate per step, the steps after which SB3 trains and copies the target, the step count."""
    mdp = envs.make("frozen_lake", 0, size=5)
    X = mdp.features("rbf50")
    T, ls, tui, frac = 1202, 301, 200, 0.3
    rec: dict[str, list] = {"eps": [], "n_updates": [], "copies": []}

    class Rec(BaseCallback):
        def _on_step(self) -> bool:  # called after the env step, before _on_step / train
            rec["eps"].append(self.model.exploration_rate)
            rec["n_updates"].append(self.model._n_updates)
            return True

    import stable_baselines3.dqn.dqn as sb3_dqn

    orig = sb3_dqn.polyak_update

    def spy(params, target_params, tau):
        if not isinstance(params, list):  # the q_net copy (the batch-norm call passes an empty list)
            rec["copies"].append(model.num_timesteps)
        return orig(params, target_params, tau)

    with torch.random.fork_rng(devices=[]):
        model = DQN("MlpPolicy", TabularEnv(mdp, X, horizon=25), learning_starts=ls, target_update_interval=tui,
                    exploration_fraction=frac, train_freq=4, seed=0, device="cpu")
        sb3_dqn.polyak_update = spy
        try:
            model.learn(T, callback=Rec())
        finally:
            sb3_dqn.polyak_update = orig
    sch = db.dqn_schedule(T, learning_starts=ls, train_freq=4, target_update_interval=tui, exploration_fraction=frac)
    assert sch.n_steps == model.num_timesteps == 1204  # whole rollouts of train_freq steps
    np.testing.assert_array_equal(sch.eps, rec["eps"])  # bitwise: the same float expression
    trains_before = np.concatenate([[0], np.cumsum(sch.train)[:-1]])
    np.testing.assert_array_equal(trains_before, rec["n_updates"])
    np.testing.assert_array_equal(np.flatnonzero(sch.target_update) + 1, rec["copies"])
    assert model._n_updates == sch.train.sum() == (1204 - 304) // 4 + 1
    assert np.array_equal(sch.warmup, np.arange(1204) < ls)


def test_batch_independent_deterministic_and_global_state_untouched() -> None:
    mdp = random_tabular_mdp(np.random.default_rng(3), n_states=9, n_actions=3, horizon=25)
    kw = dict(TINY, total_timesteps=2_000, learning_rate=1e-3)
    np.random.seed(7)
    before, torch_before = np.random.get_state()[1].copy(), torch.random.get_rng_state().clone()
    batch = db.train_batch(mdp, sigmas=[0.0, 1.0, 3.0], seeds=[0, 4, 4], **kw)
    assert np.array_equal(np.random.get_state()[1], before)
    assert torch.equal(torch.random.get_rng_state(), torch_before)
    for res, (sg, sd) in zip(batch, [(0.0, 0), (1.0, 4), (3.0, 4)]):
        (alone,) = db.train_batch(mdp, sigmas=[sg], seeds=[sd], **kw)
        for f in ("policy", "state_occupancy", "state_action_occupancy", "curve"):
            assert getattr(res, f).tobytes() == getattr(alone, f).tobytes(), (sg, sd, f)
        assert res.diagnostics["final_loss"] == alone.diagnostics["final_loss"]  # bitwise same network
        assert res.diagnostics["n_updates"] == (2_000 - TINY["learning_starts"]) // 4
    # noise changes the training (same seed 4, sigma 1 vs 3); the results are exactly evaluated policies
    assert batch[1].diagnostics["final_loss"] != batch[2].diagnostics["final_loss"]
    v0 = solvers.policy_evaluation(mdp, batch[0].policy, stationary=True)[0]
    assert batch[0].expected_return == pytest.approx(float(mdp.start @ v0), rel=1e-10, abs=1e-10)


def test_sigma0_learns_frozen_lake_5x5() -> None:
    mdp = envs.make("frozen_lake", 0, size=5)
    res = db.train_batch(mdp, sigmas=[0.0] * 4, seeds=[0, 1, 2, 3], **SHORT)
    norm = np.array([r.diagnostics["normalised_return"] for r in res])
    # The training run depends on the CPU's torch / MKL kernels (an AVX512 host trains other nets than an
    # AVX2 one), so this checks learning (0 = the uniform policy, 1 = optimal) on the four seeds together.
    assert norm.mean() > 0.7 and norm.min() > 0.5, norm
    for r in res:
        assert r.policy.shape == (25, 4) and np.all(r.policy.sum(1) == 1.0)
        assert r.curve.shape == (10, 2) and r.curve[-1, 0] == SHORT["total_timesteps"]
        assert r.state_occupancy.sum() == pytest.approx(solvers.total_mass(mdp.gamma, mdp.horizon))


def test_cli_dqfn_batch_writes_one_file_per_run(tmp_path, capsys) -> None:
    from reward_privacy.cli import main
    from reward_privacy.mdp import load_npz

    mdp = envs.make("frozen_lake", 0, size=5)
    mdp.save(tmp_path / "m.npz")
    out = str(tmp_path / "d_s{sigma}_seed{seed}.npz")
    argv = ["baseline", "dqfn-batch", "--mdp", str(tmp_path / "m.npz"), "--sigmas", "0", "0.5", "--seeds", "1", "2",
            "--timesteps", "800", "--learning-starts", "200", "--target-update", "100", "--out", out]
    assert main(argv) == 0
    (ref,) = db.train_batch(mdp, sigmas=[0.5], seeds=[2], total_timesteps=800, learning_starts=200,
                            target_update_interval=100)
    d = load_npz(tmp_path / "d_s0.5_seed2.npz", required=("policy", "expected_return", "curve", "sigma", "seed"))
    assert d["policy"].tobytes() == ref.policy.tobytes() and float(d["expected_return"]) == ref.expected_return
    assert float(d["sigma"]) == 0.5 and int(d["seed"]) == 2
    first = (tmp_path / "d_s0_seed1.npz").read_bytes()
    assert main(argv) == 0 and (tmp_path / "d_s0_seed1.npz").read_bytes() == first
    assert len(list(tmp_path.glob("d_*.npz"))) == 4
    assert main(argv[:-1] + [str(tmp_path / "d.npz")]) == 2 and "{sigma}" in capsys.readouterr().err
    with pytest.raises(ValueError, match="repeats"):
        db.train_grid(mdp, sigmas=[0.5, 0.5], seeds=[1], total_timesteps=10)


@pytest.mark.parametrize(
    "kw, field",
    [(dict(sigmas=[0.0, 1.0], seeds=[0]), "seeds"), (dict(sigmas=[-1.0], seeds=[0]), "sigmas"),
     (dict(sigmas=[0.0], seeds=[-1]), "seeds"), (dict(sigmas=[], seeds=[]), "sigmas"),
     (dict(sigmas=[0.0], seeds=[0], gamma=2.0), "gamma"), (dict(sigmas=[0.0], seeds=[0], batch_size=0), "batch_size")],
)
def test_bad_input(kw: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        db.train_batch(envs.make("frozen_lake", 0, size=5), **kw)
