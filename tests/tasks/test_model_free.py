"""Model-free planners (SB3): the pure pieces, the reward plumbing and tiny-budget runs."""

import dataclasses

import numpy as np
import pytest
import torch

from reward_privacy import envs, planners, solvers
from reward_privacy.planners import model_free as mf
from reward_privacy.task_rollout import ReturnEstimate

torch.set_num_threads(1)

TINY = mf.ModelFreeConfig(reference_steps=300, mm_rounds=2, mm_round_steps=200, meir_steps=200, meir_bisect=0,
                          sac_learning_starts=100, sac_batch_size=32, sac_buffer_size=2_000, sac_net_arch=(16, 16),
                          n_eval_episodes=4, round_eval_episodes=2, ppo_n_steps=150, ppo_batch_size=75,
                          ppo_n_epochs=2)


@pytest.fixture(scope="module")
def ref():
    return mf.task_reference("point_rooms", 0, TINY)


# ------------------------------------------------------------------ pure pieces
def test_dual_update_moves_lambda_up_below_e_min_and_down_projected_at_zero_above():
    assert mf.dual_update(1.0, e_round=2.0, e_min=3.0, step=0.5, scale=2.0) == pytest.approx(1.25)
    assert mf.dual_update(1.0, e_round=4.0, e_min=3.0, step=0.5, scale=2.0) == pytest.approx(0.75)
    assert mf.dual_update(0.1, e_round=10.0, e_min=3.0, step=1.0, scale=1.0) == 0.0
    assert mf.dual_update(2.0, e_round=3.0, e_min=3.0, step=5.0, scale=1.0) == 2.0
    with pytest.raises(ValueError, match="scale"):
        mf.dual_update(1.0, 1.0, 1.0, 1.0, 0.0)


def test_scale_search_returns_the_smallest_meeting_scale_of_a_monotone_callable():
    calls = []

    def meets(k):
        calls.append(k)
        return k >= 7.0

    res = mf.search_scale(meets, 1.0, 64.0, n_bisect=6)
    assert res.met and 7.0 <= res.scale < 7.0 * (64.0 ** (1 / 64)) ** 1.01 + 1e-9
    assert len(calls) == 2 + 6 and calls[:2] == [64.0, 1.0]
    assert all(ok == (k >= 7.0) for k, ok in res.trials)
    assert res.scale == min(k for k, ok in res.trials if ok)
    lo = mf.search_scale(lambda k: True, 2.0, 8.0, 3)
    assert lo.met and lo.scale == 2.0 and len(lo.trials) == 2
    none = mf.search_scale(lambda k: False, 2.0, 8.0, 3)
    assert not none.met and none.scale == 8.0 and len(none.trials) == 1
    with pytest.raises(ValueError, match="lo, hi"):
        mf.search_scale(meets, 0.0, 1.0, 1)


def test_e_min_check_and_shortfall():
    est = ReturnEstimate(10.0, 1.0, 100)
    assert mf.shortfall(est, 12.0) == 0.0 and est.meets(12.0)
    assert mf.shortfall(est, 12.5) == pytest.approx(0.5) and not est.meets(12.5)
    assert mf.e_min_from_fraction(0.25, e_star=9.0, e_hat=1.0) == pytest.approx(3.0)
    mf.check_e_min(12.0, est)
    with pytest.raises(ValueError, match=r"e_min: 12.5 is above E\* \+ 2 se"):
        mf.check_e_min(12.5, est)
    with pytest.raises(ValueError, match="fraction: 1.5"):
        mf.e_min_from_fraction(1.5, 1.0, 0.0)


def test_bad_inputs_name_the_field():
    with pytest.raises(ValueError, match="mm_round_steps: -1"):
        mf.ModelFreeConfig(mm_round_steps=-1)
    with pytest.raises(ValueError, match="reference_steps"):
        mf.ModelFreeConfig(reference_steps=1.5)
    with pytest.raises(ValueError, match="anti_clip"):
        mf.ModelFreeConfig(anti_clip=(3.0, 1.0))
    with pytest.raises(ValueError, match="mm_select"):
        mf.ModelFreeConfig(mm_select="best")
    with pytest.raises(ValueError, match="unknown"):
        TINY.replace(no_such_field=1)
    with pytest.raises(ValueError, match="task name: 'nope'"):
        mf.plan_task("nope", "mm", seed=0, fraction=0.5, config=TINY)
    with pytest.raises(ValueError, match="planner: 'dqfn'"):
        mf.plan_task("point_rooms", "dqfn", seed=0, fraction=0.5, config=TINY)
    with pytest.raises(ValueError, match="seed: -1"):
        mf.plan_task("point_rooms", "mm", seed=-1, fraction=0.5, config=TINY)


def test_e_min_above_e_star_and_ambiguous_constraints_are_errors(ref):
    top = ref.e_star.mean + 2 * ref.e_star.se
    with pytest.raises(ValueError, match="above E"):
        mf.plan_task("point_rooms", "mm", seed=0, e_min=top + 1.0, config=TINY, ref=ref)
    with pytest.raises(ValueError, match="exactly one"):
        mf.plan_task("point_rooms", "mm", seed=0, e_min=0.0, fraction=0.5, config=TINY, ref=ref)
    with pytest.raises(ValueError, match="exactly one"):
        mf.plan_task("point_rooms", "meir", seed=0, config=TINY, ref=ref)
    with pytest.raises(ValueError, match="ref: a reference of task 'point_rooms'"):
        mf.plan_task("point_zigzag", "mm", seed=0, fraction=0.5, config=TINY, ref=ref)


# ------------------------------------------------------------------ reward plumbing
def test_anti_reward_is_minus_the_log_density_clipped(ref):
    task = envs.make_task("point_rooms", 0)
    rng = np.random.default_rng(0)
    obs = task.sample_states(rng, 64).astype(np.float32)
    acts = rng.uniform(-1, 1, (64, 2)).astype(np.float32)
    acts[:4] = [[1.0, 1.0], [-1.0, 1.0], [0.999999, -1.0], [0.0, 0.0]]  # the squash's edges
    wide = mf.sac_anti_reward(ref.model, (-1e9, 1e9))
    lp = wide.log_prob(obs, acts)
    np.testing.assert_allclose(wide.batch(obs, acts), -lp)
    clipped = mf.sac_anti_reward(ref.model, (-1.0, 2.0)).batch(obs, acts)
    np.testing.assert_allclose(clipped, np.clip(-lp, -1.0, 2.0))
    assert clipped.min() >= -1.0 and clipped.max() <= 2.0
    # log_prob agrees with SB3's own density of the actor's sampled actions
    with torch.no_grad():
        o = torch.as_tensor(obs)
        a, logp = ref.model.actor.action_log_prob(o)
    np.testing.assert_allclose(wide.log_prob(obs, a.numpy()), logp.numpy(), rtol=1e-3, atol=1e-3)
    assert mf.sac_anti_reward(ref.model)(obs[5], acts[5]) == pytest.approx(
        float(np.clip(-lp[5], -5.0, mf.ANTI_CEIL)), rel=1e-6)
    with pytest.raises(ValueError, match="clip"):
        mf.sac_anti_reward(ref.model, (1.0, 1.0))


def test_reward_wrapper_gives_lam_r_plus_anti_for_the_pre_step_state_and_the_action(ref):
    task = envs.make_task("point_rooms", 0)
    anti = mf.sac_anti_reward(ref.model, (-5.0, mf.ANTI_CEIL))
    holder = mf.LamHolder(3.0)
    env = mf.LagrangianReward(task.make_env(), anti, holder)
    obs, _ = env.reset(seed=4)
    rng = np.random.default_rng(1)
    for t in range(20):
        if t == 10:
            holder.lam = 0.5  # the holder is read at every step
        a = rng.uniform(-1, 1, 2).astype(np.float32)
        r_true, r_minus = float(task.reward(obs.astype(np.float64))), anti(obs, a)
        obs2, r, _, _, info = env.step(a)
        assert info["true_reward"] == pytest.approx(r_true, rel=1e-6)
        assert info["anti_reward"] == r_minus
        assert r == pytest.approx(holder.lam * info["true_reward"] + r_minus, rel=1e-12)
        obs = obs2


def test_replay_buffer_scores_samples_with_the_current_lambda():
    from gymnasium import spaces

    holder = mf.LamHolder(2.0)
    buf = mf._lagrangian_buffer_class()(10, spaces.Box(0, 1, (2,)), spaces.Box(-1, 1, (2,)), holder=holder)
    for i in range(5):
        buf.add(np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)), np.array([99.0]), np.array([False]),
                [{"true_reward": float(i), "anti_reward": 10.0 * i}])
    idx = np.arange(5)
    np.testing.assert_allclose(buf._get_samples(idx).rewards.numpy().ravel(), 2.0 * idx + 10.0 * idx)
    holder.lam = 0.0
    np.testing.assert_allclose(buf._get_samples(idx).rewards.numpy().ravel(), 10.0 * idx)


# ------------------------------------------------------------------ tiny runs
def test_same_config_and_seed_give_the_same_numbers(ref):
    state = np.random.get_state()[1].copy(), torch.random.get_rng_state().clone()
    a = mf.plan_task("point_rooms", "mm", seed=0, fraction=0.5, config=TINY, ref=ref)
    b = mf.plan_task("point_rooms", "mm", seed=0, fraction=0.5, config=TINY, ref=ref)
    assert np.array_equal(np.random.get_state()[1], state[0]) and torch.equal(torch.random.get_rng_state(), state[1])
    assert a.estimate == b.estimate and a.lam_trace == b.lam_trace
    assert a.diagnostics["round_return"] == b.diagnostics["round_return"]
    assert len(a.lam_trace) == TINY.mm_rounds and a.steps == {"mm": 400}
    assert a.meets == (a.shortfall == 0.0) and a.meets == a.estimate.meets(a.e_min)
    assert a.e_min == pytest.approx(ref.e_hat.mean + 0.5 * (ref.e_star.mean - ref.e_hat.mean))
    r1 = mf.task_reference("point_rooms", 0, TINY)
    assert r1.e_star == ref.e_star and r1.e_hat == ref.e_hat


def test_meir_runs_and_reports_its_trials(ref):
    p = mf.plan_task("point_rooms", "meir", seed=0, fraction=0.25, config=TINY, ref=ref)
    assert p.planner == "meir" and len(p.lam_trace) in (1, 2) and p.lam in p.lam_trace
    assert p.steps == {"meir": len(p.lam_trace) * TINY.meir_steps}
    assert p.meets == (p.shortfall == 0.0) and p.estimate.n == TINY.n_eval_episodes
    assert np.asarray(p.policy(np.array([0.2, 0.2], np.float32))).shape == (2,)


def test_reference_round_trips_through_save_and_load(ref, tmp_path):
    mf.save_reference(ref, str(tmp_path))
    back = mf.load_reference(str(tmp_path))
    assert back.e_star == ref.e_star and back.task == ref.task
    obs = np.array([[0.2, 0.3]], np.float32)
    acts = np.array([[0.1, -0.4]], np.float32)
    want = mf.sac_anti_reward(ref.model).batch(obs, acts)
    assert mf.sac_anti_reward(back.model).batch(obs, acts) == pytest.approx(want)


def test_tabular_grounding_runs_ppo_and_gives_an_exact_occupancy():
    mdp = envs.make("frozen_lake_5x5", 0)
    ref = planners.reference(mdp)
    cfg = TINY.replace(mm_round_steps=150)
    p = mf.plan_tabular(mdp, seed=0, fraction=0.5, config=cfg, ref=ref)
    assert p.e_min == pytest.approx(float(planners.constraint_grid(ref, [0.5])[0]))
    pi = p.policy_table
    assert pi.shape == (mdp.n_states, mdp.n_actions) and np.allclose(pi.sum(axis=1), 1.0)
    occ = mf.tabular_occupancy(mdp, pi)
    exact = planners.plan(mdp, "mm", e_min=p.e_min, ref=ref, anti_reward="tau_kl", method="exact")
    assert occ.state.sum() == pytest.approx(exact.state_occupancy.sum())
    assert occ.state.sum() == pytest.approx(solvers.total_mass(mdp.gamma, mdp.horizon))
    assert p.estimate.mean == pytest.approx(float(np.sum(occ.state_action * mdp.reward_sa)))
    assert p.meets == (p.shortfall == 0.0) and len(p.lam_trace) == cfg.mm_rounds
    again = mf.plan_tabular(mdp, seed=0, fraction=0.5, config=cfg, ref=ref)
    assert np.array_equal(again.policy_table, pi)
    with pytest.raises(ValueError, match="mm_round_steps"):
        mf.plan_tabular(mdp, seed=0, fraction=0.5, config=cfg.replace(mm_round_steps=100), ref=ref)


def test_config_is_frozen_and_replace_keeps_tuples():
    cfg = TINY.replace(anti_clip=[-2.0, 3.0])
    assert cfg.anti_clip == (-2.0, 3.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.mm_rounds = 3  # type: ignore[misc]


def test_cli_task_reference_and_task_plan_write_their_files(tmp_path):
    import json

    from reward_privacy.cli import main

    over = tmp_path / "cfg.json"
    fields = {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(TINY).items()}
    over.write_text(json.dumps(fields))
    rdir = tmp_path / "ref"
    assert main(["task-reference", "--task", "point_zigzag", "--seed", "1", "--config", str(over),
                 "--out", str(rdir)]) == 0
    out, zipped = tmp_path / "run.json", tmp_path / "policy.zip"
    assert main(["task-plan", "--task", "point_zigzag", "--seed", "1", "--planner", "mm", "--fraction", "0.5",
                 "--reference", str(rdir), "--config", str(over), "--out", str(out), "--model-out", str(zipped)]) == 0
    got = json.loads(out.read_text())
    from reward_privacy.experiments import load_sac_policy

    act = load_sac_policy(str(zipped), 0)(np.array([0.1, 0.1], dtype=np.float32))
    assert got["model"] == str(zipped) and act.shape == (2,) and np.all(np.abs(act) <= 1.0)
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left behind
    assert got["planner"] == "mm" and len(got["lam_trace"]) == TINY.mm_rounds and got["steps"] == {"mm": 400}
    assert got["meets"] == (got["shortfall"] == 0.0) and got["config"]["mm_round_steps"] == TINY.mm_round_steps
    bad = tmp_path / "bad.json"
    assert main(["task-plan", "--task", "point_zigzag", "--seed", "2", "--planner", "mm", "--fraction", "0.5",
                 "--reference", str(rdir), "--config", str(over), "--out", str(bad)]) == 2
    assert not bad.exists()


def test_mm_warm_start_begins_at_the_reference_policy(ref):
    """With no training rounds' steps, a warm-started MM policy is pi* itself: the same actions on the
    same evaluation episodes, so the same return estimate as E*; a cold start differs."""
    cfg = TINY.replace(mm_round_steps=0, mm_rounds=1, mm_warm_start=True)
    warm = mf.plan_task("point_rooms", "mm", seed=0, fraction=0.5, config=cfg, ref=ref)
    assert warm.estimate == ref.e_star
    cold = mf.plan_task("point_rooms", "mm", seed=0, fraction=0.5, config=cfg.replace(mm_warm_start=False), ref=ref)
    assert cold.estimate != ref.e_star
    with pytest.raises(ValueError, match="mm_warm_start"):
        TINY.replace(mm_warm_start="yes")


def test_normalised_lagrangian_reward_is_a_positive_rescaling_with_the_same_maximiser():
    """(lam r + r-) / (1 + lam) orders every pair of (r, r-) outcomes as lam r + r- does, for each lambda,
    and stays within the range of r and r- (its scale does not grow with lambda)."""
    rng = np.random.default_rng(3)
    r, rm = rng.uniform(0, 1, 200), rng.uniform(-5, 18.4, 200)
    for lam in (0.0, 0.3, 10.0, 1e4):
        raw, norm = mf.LamHolder(lam).combine(r, rm), mf.LamHolder(lam, normalise=True).combine(r, rm)
        np.testing.assert_allclose(norm * (1.0 + lam), raw, rtol=1e-12, atol=1e-12)
        assert np.array_equal(np.argsort(raw, kind="stable"), np.argsort(norm, kind="stable"))
        assert norm.min() >= min(r.min(), rm.min()) - 1e-12 and norm.max() <= max(r.max(), rm.max()) + 1e-12
    from gymnasium import spaces

    holder = mf.LamHolder(4.0, normalise=True)
    buf = mf._lagrangian_buffer_class()(10, spaces.Box(0, 1, (2,)), spaces.Box(-1, 1, (2,)), holder=holder)
    for i in range(3):
        buf.add(np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)), np.array([99.0]), np.array([False]),
                [{"true_reward": float(i), "anti_reward": 5.0}])
    np.testing.assert_allclose(buf._get_samples(np.arange(3)).rewards.numpy().ravel(),
                               (4.0 * np.arange(3) + 5.0) / 5.0, rtol=1e-6)
    with pytest.raises(ValueError, match="mm_normalise"):
        TINY.replace(mm_normalise=1)


@pytest.mark.parametrize("select, want", [("best_feasible", 1), ("last_feasible", 2), ("last", 3)])
def test_round_selection_rules(select, want):
    """Rounds (return, anti-return) with E_min = 20: rounds 1 and 2 are feasible, round 1 has the larger
    anti-return; 'best_feasible' restores round 1, 'last_feasible' round 2, 'last' keeps round 3."""
    rounds = iter([(10.0, 5.0), (25.0, 3.0), (30.0, 1.0), (15.0, 9.0)])
    state = {"k": -1}

    def learn(n):
        state["k"] += 1

    cfg = TINY.replace(mm_rounds=4, mm_select=select)
    out = mf._primal_dual(learn, lambda: next(rounds), lambda: state["k"], lambda k: state.update(k=k),
                          mf.LamHolder(1.0), 20.0, 10.0, cfg)
    assert out["selected_round"] == want and state["k"] == want
    assert out["lam"] == out["lam_trace"][want]


def test_no_feasible_round_keeps_the_last():
    rounds = iter([(1.0, 5.0), (2.0, 3.0)])
    out = mf._primal_dual(lambda n: None, lambda: next(rounds), lambda: None, lambda s: None,
                          mf.LamHolder(1.0), 20.0, 10.0, TINY.replace(mm_rounds=2, mm_select="best_feasible"))
    assert out["selected_round"] == 1


def test_meir_warm_start_trials_begin_at_the_reference_policy(ref):
    """With no steps, each warm-started MEIR trial is pi*: it meets E_min, and its estimate is E*."""
    cfg = TINY.replace(meir_steps=0, meir_bisect=0, meir_warm_start=True)
    warm = mf.plan_task("point_rooms", "meir", seed=0, fraction=0.5, config=cfg, ref=ref)
    assert warm.estimate == ref.e_star and warm.meets
    assert warm.lam == cfg.meir_scale_lo  # pi* meets at the top and at the bottom of the range alike
    cold = mf.plan_task("point_rooms", "meir", seed=0, fraction=0.5, config=cfg.replace(meir_warm_start=False), ref=ref)
    assert cold.estimate != ref.e_star
