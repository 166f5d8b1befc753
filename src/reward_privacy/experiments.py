"""Experiments: compositions that join a planner and an observer (Table 1's DQFN comparison).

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

__all__ = ["ANTI_REWARDS", "compare"]

ANTI_REWARDS: dict[str, dict[str, Any]] = {"tau_kl": {}, "w1_nn": {"action_encoding": True}}


def _observe(mdp: TabularMDP, rho_s: np.ndarray, observer: str, seed: int,
             e_star: float, e_hat: float) -> dict[str, float]:
    rec = observers.observe(observer, mdp, state_occupancy=rho_s, seed=seed)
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
