"""MMBE: Boltzmann randomisation of an MM policy (the authors' ``BE``; appendix "Action predictability").

``Q^{pi_MM}`` is evaluated exactly over the finite horizon under the *unscaled* ``R_new = lambda R + r-``
(``Q_{H-1} = R_new``, ``Q_t = R_new + gamma P V_{t+1}``, ``V_t = sum_a pi Q_t``), averaged over t, and
``pi_BE = softmax(Q_bar / beta)``; the occupancy is recomputed. The constraint is not enforced: the
shortfall is reported as ``diagnostics["constraint_slack"]``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.special import softmax

from .. import solvers
from ..mdp import TabularMDP
from ._types import PlanResult


def time_averaged_q(mdp: TabularMDP, policy: np.ndarray, reward_sa: np.ndarray) -> np.ndarray:
    """``Q_bar[s, a] = mean_t Q_t[s, a]`` (reward units) of a stationary policy (S, A)."""
    V = solvers.policy_evaluation(mdp, policy, reward_sa, stationary=True)  # (H, S)
    H, S, A = V.shape[0], mdp.n_states, mdp.n_actions
    Q = np.broadcast_to(reward_sa, (H, S, A)).copy()
    if H > 1:
        Q[:-1] += mdp.gamma * np.einsum("sat,ht->hsa", mdp.P, V[1:])
    return Q.mean(axis=0)


def boltzmann(mdp: TabularMDP, mm_result: PlanResult, r_minus: np.ndarray, beta: float) -> PlanResult:
    """MMBE from an MM result (stationary policy) at temperature ``beta`` > 0."""
    if not (np.isfinite(beta) and beta > 0):
        raise ValueError(f"beta: {beta!r}; the Boltzmann temperature must be a finite number > 0")
    pi_mm = mm_result.policy
    if pi_mm.ndim != 2:
        raise ValueError(f"mm_result.policy: shape {pi_mm.shape}; MMBE needs a stationary (S, A) MM policy")
    R_new = mm_result.lam * mdp.reward_sa + r_minus
    q_bar = time_averaged_q(mdp, pi_mm, R_new)
    pi = softmax(q_bar / beta, axis=1)
    occ = solvers.occupancy(mdp, pi, stationary=True)
    E = float(solvers.expected_return(occ.state_action, mdp.reward_sa))
    diag = dict(mm_result.diagnostics)
    diag.update({"beta": float(beta), "e_mm": float(mm_result.expected_return),
                 "constraint_slack": E - mm_result.e_min, "entropy_mm": float(mm_result.entropy),
                 "objective": float(np.sum(occ.state_action * r_minus))})
    if "exact_objective" in diag:  # the gap of the Boltzmann policy itself to the exact MM optimum
        diag["exact_gap"] = diag["exact_objective"] - diag["objective"]
        span = diag.get("objective_span", float("nan"))
        diag["exact_gap_norm"] = diag["exact_gap"] / span if span > 0 else float("nan")
    return dataclasses.replace(
        mm_result, planner="mmbe", policy=pi, state_occupancy=occ.state,
        state_action_occupancy=occ.state_action, expected_return=E,
        entropy=float(solvers.causal_entropy(occ.state_action)), diagnostics=diag,
    )
