"""MEIR (Max Entropy Intentional Randomisation): soft VI on ``lambda R`` at inverse temperature 1,
lambda by the binary search of Algorithm 3 in [0, 250] (tol 1e-4, 750 evaluations; the authors'
``MaxEnt``). By Lemma 1 the result is MERL on ``lambda* R``; the policy is time-varying (H, S, A) and
the occupancy is that policy's.

Below the uniform policy's return (``E_min <= E_uniform``) MEIR's solution is the uniform policy
(lambda* = 0), as the authors' r = 0 case. Where ``mdp.baseline == "zero"`` (Frozen Lake, E_hat = 0 but
the uniform policy earns less) the search runs at r = 0 too, so the constraint holds (the authors used
the uniform policy there, which misses it).
"""

from __future__ import annotations

import numpy as np

from .. import solvers
from ..mdp import TabularMDP
from ._fast import soft_vi_occupancy
from ._search import LAM_MAX, TOL, bisect_batch, bisect_scalar
from ._types import PlanResult

N_ITER = 750


def evaluate_batch(mdp: TabularMDP, lams: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For lambdas (b,): E (b,), time-varying policies (b, H, S, A), occupancies rho_sa (b, S, A)."""
    R = mdp.reward_sa
    pi, rho = soft_vi_occupancy(mdp, np.asarray(lams)[:, None, None] * R, 1.0)
    return solvers.expected_return(rho, R), pi, rho


def evaluate(mdp: TabularMDP, lam: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Unbatched :func:`evaluate_batch` for one lambda: (E, policy (H, S, A), rho_sa (S, A))."""
    R = mdp.reward_sa
    pi = solvers.soft_vi(mdp, lam * R, inverse_temperature=1.0).policy
    rho = solvers.occupancy(mdp, pi, stationary=False).state_action
    return solvers.expected_return(rho, R), pi, rho


def _result(mdp: TabularMDP, e_min: float, lam: float, pi: np.ndarray, rho: np.ndarray, diag: dict) -> PlanResult:
    E = float(solvers.expected_return(rho, mdp.reward_sa))
    return PlanResult(
        planner="meir", policy=pi, state_occupancy=rho.sum(axis=1), state_action_occupancy=rho,
        expected_return=E, lam=float(lam), e_min=float(e_min), anti_reward=None,
        entropy=float(solvers.causal_entropy(rho)), diagnostics=diag,
    )


def uniform_result(mdp: TabularMDP, e_min: float) -> PlanResult:
    """The uniform policy as a MEIR result at ``e_min`` (lambda = 0; the authors' choice for r < 0.1,
    whatever E_min is: its ``constraint_slack`` may be negative where E_hat exceeds the uniform return)."""
    res = _uniform(mdp, e_min)
    res.diagnostics["constraint_slack"] = res.expected_return - float(e_min)
    return res


def _uniform(mdp: TabularMDP, e_min: float) -> PlanResult:
    H = int(mdp.horizon)
    pi = np.broadcast_to(solvers.uniform_policy(mdp), (H, mdp.n_states, mdp.n_actions)).copy()
    rho = solvers.occupancy(mdp, pi, stationary=False).state_action
    return _result(mdp, e_min, 0.0, pi, rho, {"method": "uniform", "iterations": 0, "converged": 1})


def meir_grid(mdp: TabularMDP, e_mins: np.ndarray, *, n_iter: int = N_ITER, tol: float = TOL,
              lam_max: float = LAM_MAX) -> list[PlanResult]:
    """MEIR at each E_min (lockstep bisection, one batched soft VI per iteration)."""
    e_mins = np.asarray(e_mins, dtype=np.float64).reshape(-1)
    e_uni = solvers.uniform_return(mdp)
    out: list[PlanResult | None] = [None] * e_mins.size
    todo = [i for i, e in enumerate(e_mins) if e > e_uni]
    for i, e in enumerate(e_mins):
        if i not in todo:
            out[i] = _uniform(mdp, float(e))
    if todo:
        res = bisect_batch(lambda l: evaluate_batch(mdp, l), e_mins[todo], n_iter=n_iter, tol=tol, lam_max=lam_max)
        for i, s in zip(todo, res):
            diag = {"method": "bisection", "iterations": len(s.lams), "converged": int(s.converged),
                    "stalled": int(s.stalled)}
            out[i] = _result(mdp, float(e_mins[i]), s.lam, s.value[1], s.value[2], diag)
    for res in out:
        res.diagnostics["constraint_slack"] = res.expected_return - res.e_min  # type: ignore[union-attr]
    return out  # type: ignore[return-value]


def meir(mdp: TabularMDP, e_min: float, *, n_iter: int = N_ITER, tol: float = TOL,
         lam_max: float = LAM_MAX) -> PlanResult:
    """MEIR at one E_min by the scalar Algorithm 3."""
    if e_min <= solvers.uniform_return(mdp):
        return _uniform(mdp, float(e_min))
    s = bisect_scalar(lambda l: evaluate(mdp, l), float(e_min), n_iter=n_iter, tol=tol, lam_max=lam_max)
    diag = {"method": "bisection", "iterations": len(s.lams), "converged": int(s.converged),
            "stalled": int(s.stalled)}
    return _result(mdp, float(e_min), s.lam, s.value[1], s.value[2], diag)
