"""Experiments: compositions that join a planner and an observer (Table 1's DQFN comparison; the
continuous tasks' observation and the tabular grounding of the model-free MM).

Layer: above ``planners``, ``observers`` and ``baselines`` (which never import each other, nor this
module); only the CLI, the workflow and the tests import it.

Table 1's comparison: the DQFN policy against MM at the same return, as seen by MCE-IRL.

For a trained :class:`~reward_privacy.baselines.dqfn.DQFNResult` with return E_dp
(``original_code.md`` section 7, "Occupancy and comparison"):

- the observer (MCE-IRL, ``mce_paper`` by default) on the DQFN policy's exact state occupancy;
- MM with the tau-KL anti-reward at E_min = E_dp, then the observer on its state occupancy;
- MM with the state-action W-1 NN anti-reward (``w1_nn``, action encoding) at E_min = E_dp, then the observer.

E_min is clipped into MM's feasible range [E-, E*] (recorded); an anti-reward whose E- exceeds E_hat
(``planners.SeedSkipped``) is recorded as skipped, never silently.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import metrics, observers, planners, solvers
from .baselines.dqfn import DQFNResult
from .mdp import TabularMDP

__all__ = ["ANTI_REWARDS", "airl_config", "compare", "grounding_cell", "load_sac_policy",
           "model_free_config", "observe_task_policy", "sac_learner"]

ANTI_REWARDS: dict[str, dict[str, Any]] = {"tau_kl": {}, "w1_nn": {"action_encoding": True}}


def _observe(mdp: TabularMDP, rho_s: np.ndarray, observer: str, seed: int,
             e_star: float, e_hat: float, **params: Any) -> dict[str, float]:
    rec = observers.observe(observer, mdp, state_occupancy=rho_s, seed=seed, **params)
    return metrics.score(mdp, rec.reward, e_star=e_star, e_hat=e_hat)


def compare(
    mdp: TabularMDP,
    result: DQFNResult,
    *,
    seed: int = 0,
    observer: str = "mce_paper",
    anti_rewards: dict[str, dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """Score DQFN and MM-at-E_dp against ``observer``.

    Returns a flat dict: ``e_dp``, ``e_dp_normalised`` (unclipped, as the authors), ``dqfn_<metric>``
    and, per anti-reward name, ``<name>_<metric>``, ``<name>_e_min``, ``<name>_return`` or
    ``<name>_skipped`` (the reason).
    """
    ref = planners.reference(mdp)
    e_star, e_hat = float(ref.e_star), float(ref.e_hat)
    e_dp = float(result.expected_return)
    out: dict[str, Any] = {
        "e_dp": e_dp,
        "e_dp_normalised": (e_dp - e_hat) / (e_star - e_hat),
        "e_star": e_star,
        "e_hat": e_hat,
    }
    out.update({f"dqfn_{k}": v for k, v in _observe(mdp, result.state_occupancy, observer, seed, e_star, e_hat).items()})
    for name, params in (ANTI_REWARDS if anti_rewards is None else anti_rewards).items():
        try:
            from . import anti_rewards as _anti

            anti = _anti.make(name, mdp, ref, rng=np.random.default_rng(seed), **params)
            planners.check_anti_reward(ref, anti, seed)
        except planners.SeedSkipped as exc:
            out[f"{name}_skipped"] = str(exc)
            continue
        e_min = float(np.clip(e_dp, anti.e_minus, e_star))
        plan = planners.plan(mdp, "mm", e_min=e_min, ref=ref, anti_reward=anti, seed=seed)
        out[f"{name}_e_min"] = e_min
        out[f"{name}_e_min_clipped"] = bool(e_min != e_dp)
        out[f"{name}_return"] = float(solvers.expected_return(plan.state_action_occupancy, mdp.reward_sa))
        out.update({f"{name}_{k}": v for k, v in _observe(mdp, plan.state_occupancy, observer, seed, e_star, e_hat).items()})
    return out


# ------------------------------------------------------------------------------------------ continuous tasks
# Beyond the paper: a model-free private policy on a continuous task, watched by AIRL; and the model-free
# MM (PPO) against the exact MM on a paper MDP.
def _overrides(cls: type, overrides: dict[str, Any] | None, where: str) -> dict[str, Any]:
    import dataclasses

    names = {f.name for f in dataclasses.fields(cls)}
    out = dict(overrides or {})
    bad = sorted(set(out) - names)
    if bad:
        raise ValueError(f"{where}: field(s) {bad} (values {[out[b] for b in bad]}) are unknown; "
                         f"allowed: {sorted(names)}")
    for f in dataclasses.fields(cls):
        if f.name in out and isinstance(out[f.name], list):
            out[f.name] = tuple(out[f.name])
    return out


def _build(cls: type, overrides: dict[str, Any] | None, where: str, make: Any) -> Any:
    """``make(**overrides)`` after checking the names against ``cls``'s fields; a ValueError names ``where``."""
    kw = _overrides(cls, overrides, where)
    try:
        return make(**kw)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


def model_free_config(overrides: dict[str, Any] | None = None, where: str = "model_free"):
    """``ModelFreeConfig().replace(**overrides)``; an unknown field or a bad value is a ValueError naming ``where``."""
    from .planners.model_free import ModelFreeConfig

    return _build(ModelFreeConfig, overrides, where, ModelFreeConfig().replace)


def airl_config(overrides: dict[str, Any] | None = None, where: str = "observer.airl"):
    """``AIRLConfig(**overrides)`` with the same error convention as :func:`model_free_config`."""
    from .observers.airl import AIRLConfig

    return _build(AIRLConfig, overrides, where, AIRLConfig)


def sac_learner(overrides: dict[str, Any] | None = None, where: str = "rollout"):
    """The rollout metric's ``SACLearner(**overrides)`` (``n_eval_episodes`` is not the learner's: drop it first)."""
    from .metrics_continuous import SACLearner

    return _build(SACLearner, overrides, where, SACLearner)


def load_sac_policy(path: str, seed: int) -> Any:
    """The stochastic policy (:class:`~reward_privacy.planners.model_free.SacPolicy`) of an SB3 SAC zip (``plan.model.save``). MM's model carries its Lagrangian
    replay buffer class; it is replaced by SB3's default with one slot (only the actor is used)."""
    from stable_baselines3 import SAC

    model = SAC.load(path, device="cpu", custom_objects={"replay_buffer_class": None, "replay_buffer_kwargs": {},
                                                         "buffer_size": 1})
    from .planners.model_free import SacPolicy

    return SacPolicy(model.actor, seed)


def observe_task_policy(task: Any, policy: Any, *, e_star: float, e_hat: float, n_demos: int, demo_seed: int,
                        airl: Any = None, learner: Any = None, n_eval_episodes: int = 50, seed: int = 0,
                        epic_seed: int | None = None) -> dict[str, Any]:
    """AIRL on ``n_demos`` episodes of ``policy`` (episode seeds ``demo_seed + i``), then the recovered
    reward's |Pearson| on the lattice, sampled EPIC (coverage ``task.sample_states``, generator seeded
    with ``epic_seed``, default ``seed``) and the rollout metric (``learner`` trained on it, true return
    normalised by ``e_star``, ``e_hat``: ``(J - E_hat) / (E* - E_hat)``, clipped and unclipped).

    An ``e_star`` not above ``e_hat`` leaves the rollout metric NaN, with the reason in ``rollout_error``.
    """
    from . import metrics_continuous as mc
    from . import task_rollout
    from .observers import airl as _airl

    demos = task_rollout.rollouts(task, policy, int(n_demos), int(demo_seed))
    fit = _airl.fit(task, demos, airl, seed=int(seed))
    rng = np.random.default_rng(int(seed if epic_seed is None else epic_seed))
    out: dict[str, Any] = {
        "n_demos": int(n_demos),
        "demo_return_mean": float(task_rollout.discounted_returns(demos.rews, task.gamma).mean()),
        "pearson_abs": float(mc.pearson_lattice(task, fit.reward, absolute=True)),
        "epic": float(mc.epic_sampled(task.reward, fit.reward, task.sample_states, rng, gamma=task.gamma)),
        "airl": dict(fit.diagnostics),
    }
    try:
        ro = mc.rollout_continuous(task, fit.reward, learner, seed=int(seed), n_eval_episodes=int(n_eval_episodes),
                                   e_star=float(e_star), e_hat=float(e_hat))
        out.update(rollout=ro["rollout"], rollout_unclipped=ro["rollout_unclipped"], rollout_j=ro["j"],
                   rollout_j_se=ro["j_se"])
    except ValueError as exc:
        out.update(rollout=float("nan"), rollout_unclipped=float("nan"), rollout_error=str(exc))
    return out


def grounding_cell(mdp: TabularMDP, fraction: float, seed: int, config: Any = None, *, observer: str = "mce_paper",
                   observer_params: dict[str, Any] | None = None) -> dict[str, Any]:
    """The model-free MM (``plan_tabular``: PPO, tau-KL table of the exact reference) against the exact MM
    (``planners.plan(method="exact")``) on the same anti-reward and E_min, and both seen by ``observer``.

    Returns a flat dict: E_min, E*, E_hat, both returns and anti-returns, pi*'s anti-return
    (``rho_star_sa``), the tolerance checks of :func:`reward_privacy.beyond.grounding_checks`, the total
    variation of the two (normalised) state occupancies, and ``<ppo|exact>_<metric>`` of ``metrics.score``.
    A tau-KL anti-reward whose E- exceeds E_hat (``planners.SeedSkipped``) is recorded in ``skipped``.
    """
    from . import anti_rewards as _anti
    from . import beyond
    from .planners import model_free as _mf

    cfg = model_free_config() if config is None else config
    ref = planners.reference(mdp)
    anti = _anti.tau_kl(mdp, ref)
    e_star, e_hat = float(ref.e_star), float(ref.e_hat)
    out: dict[str, Any] = {"e_star": e_star, "e_hat": e_hat, "e_minus": float(anti.e_minus), "skipped": None}
    ppo = _mf.plan_tabular(mdp, seed=int(seed), fraction=float(fraction), config=cfg, ref=ref)
    out.update(e_min=float(ppo.e_min), e_ppo=float(ppo.estimate.mean), e_ppo_anti=float(ppo.diagnostics["anti_return"]),
               ppo_lam=float(ppo.lam), ppo_lam_trace=list(ppo.lam_trace), ppo_cpu_seconds=float(ppo.cpu_seconds),
               ppo_selected_round=ppo.diagnostics.get("selected_round"))
    try:
        ex = planners.plan(mdp, "mm", e_min=float(ppo.e_min), ref=ref, anti_reward=anti, method="exact", seed=int(seed))
    except planners.SeedSkipped as exc:
        out["skipped"] = str(exc)
        return out
    e_pistar_anti = float(np.sum(ref.rho_star_sa * anti.reward))
    e_exact_anti = float(np.sum(ex.state_action_occupancy * anti.reward))
    out.update(e_exact=float(ex.expected_return), e_exact_anti=e_exact_anti, e_pistar_anti=e_pistar_anti)
    out.update(beyond.grounding_checks(e_exact_anti=e_exact_anti, e_ppo_anti=out["e_ppo_anti"],
                                       e_pistar_anti=e_pistar_anti, e_ppo=out["e_ppo"], e_min=out["e_min"],
                                       e_star=e_star, e_hat=e_hat))
    ppo_s = _mf.tabular_occupancy(mdp, ppo.policy_table).state
    out["occupancy_tv"] = beyond.total_variation(ppo_s, ex.state_occupancy)
    for name, rho in (("ppo", ppo_s), ("exact", ex.state_occupancy)):
        sc = _observe(mdp, rho, observer, int(seed), e_star, e_hat, **(observer_params or {}))
        out.update({f"{name}_{k}": float(v) for k, v in sc.items()})
    return out
