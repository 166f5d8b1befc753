"""The exact occupancy LP of MM (Appendix B), solved with scipy's HiGHS on sparse constraints.

``maximise rho . r-  s.t.  rho >= 0, flow constraints, rho . R >= E_min``; the dual value of the
reward constraint is lambda* (Eq. mm_dual). Two forms:

- :func:`solve_finite` (the exact reference for the paper's finite-horizon planner): time-indexed
  variables ``rho_t[s, a]`` for t < H (discounted, ``rho_t = gamma^t d_t pi_t``) with
  ``sum_a rho_0[s, a] = mu[s]`` and ``sum_a rho_{t+1}[s2, a] = gamma sum_{s,a} P[s, a, s2] rho_t[s, a]``.
  Its optimum upper-bounds ``rho . r-`` of every (time-varying, Markov) policy with return >= E_min.
- :func:`solve_discounted`: the stationary infinite-horizon LP of Appendix B (S*A variables,
  ``sum_a rho[s2, a] = mu[s2] + gamma sum_{s,a} P[s, a, s2] rho[s, a]``, mass 1/(1-gamma));
  ``E_min`` is used as given (infinite-horizon units).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from ..mdp import TabularMDP

LP_METHODS = ("highs", "highs-ds", "highs-ipm")


@dataclasses.dataclass(frozen=True)
class LPResult:
    """rho: ``rho[t, s, a]`` (H, S, A) or ``rho[s, a]`` (S, A); objective ``rho . r-``; lam: the reward
    constraint's dual (>= 0); e: ``rho . R``; status / message from HiGHS; seconds: solve time."""

    rho: np.ndarray
    objective: float
    lam: float
    e: float
    status: int
    message: str
    seconds: float


def _sum_over_actions(S: int, A: int) -> sp.csr_matrix:
    """M (S, S*A): ``(M x)[s] = sum_a x[s*A + a]``."""
    return sp.kron(sp.identity(S, format="csr"), np.ones((1, A)), format="csr")


def _transition_T(mdp: TabularMDP) -> sp.csr_matrix:
    """P^T (S, S*A): ``(P^T x)[s2] = sum_{s,a} P[s, a, s2] x[s*A + a]`` (zeros dropped)."""
    S, A = mdp.n_states, mdp.n_actions
    if mdp.is_sparse:
        return sp.csr_matrix(mdp.P_csr.T)
    return sp.csr_matrix(mdp.P.reshape(S * A, S).T)


def _solve(c: np.ndarray, A_eq, b_eq, R_row: np.ndarray, e_min: float, method: str):
    import time

    if method not in LP_METHODS:
        raise ValueError(f"lp method: {method!r} is unknown; expected one of {LP_METHODS}")
    t0 = time.perf_counter()
    res = linprog(
        -c, A_ub=sp.csr_matrix(-R_row[None, :]), b_ub=np.array([-float(e_min)]), A_eq=A_eq, b_eq=b_eq,
        bounds=(0, None), method=method,
    )
    secs = time.perf_counter() - t0
    return res, secs


class LPFailed(ValueError):
    """HiGHS did not solve an MM LP (numerical trouble on long horizons); names the instance."""


def _check(res, e_min: float, name: str = "") -> None:
    if res.status == 2:
        raise ValueError(f"e_min: {e_min!r} is infeasible for the MM LP of {name!r} (no policy earns it): "
                         f"{res.message}")
    if res.status != 0:
        raise LPFailed(f"HiGHS failed on the MM LP of {name!r} at e_min = {e_min!r} (status {res.status}: "
                       f"{res.message}); method 'exact' (the Lagrangian solver) solves the same problem")


def solve_finite(mdp: TabularMDP, r_minus: np.ndarray, e_min: float, *, method: str = "highs") -> LPResult:
    """The finite-horizon time-indexed MM LP (H*S*A variables)."""
    if mdp.horizon is None:
        raise ValueError("horizon: None; solve_finite needs a finite horizon (use solve_discounted)")
    S, A, H, g = mdp.n_states, mdp.n_actions, int(mdp.horizon), mdp.gamma
    M = _sum_over_actions(S, A)
    PT = _transition_T(mdp)
    shift = sp.eye(H, H, k=-1, format="csr")  # row t+1 <- column t
    A_eq = (sp.kron(sp.identity(H, format="csr"), M) - g * sp.kron(shift, PT)).tocsr()
    b_eq = np.zeros(H * S)
    b_eq[:S] = mdp.start
    r = np.broadcast_to(np.asarray(r_minus, dtype=np.float64), (S, A)).reshape(-1)
    R = np.ascontiguousarray(mdp.reward_sa).reshape(-1)
    res, secs = _solve(np.tile(r, H), A_eq, b_eq, np.tile(R, H), e_min, method)
    _check(res, e_min, mdp.name)
    rho = np.maximum(res.x, 0.0).reshape(H, S, A)
    return LPResult(rho, float(-res.fun), float(-res.ineqlin.marginals[0]), float(np.tile(R, H) @ res.x),
                    int(res.status), str(res.message), secs)


def solve_discounted(mdp: TabularMDP, r_minus: np.ndarray, e_min: float, *, method: str = "highs") -> LPResult:
    """The stationary discounted MM LP of Appendix B (S*A variables; gamma < 1)."""
    if mdp.gamma >= 1.0:
        raise ValueError(f"gamma: {mdp.gamma!r}; the discounted LP needs gamma < 1")
    S, A = mdp.n_states, mdp.n_actions
    A_eq = (_sum_over_actions(S, A) - mdp.gamma * _transition_T(mdp)).tocsr()
    r = np.broadcast_to(np.asarray(r_minus, dtype=np.float64), (S, A)).reshape(-1)
    R = np.ascontiguousarray(mdp.reward_sa).reshape(-1)
    res, secs = _solve(r, A_eq, mdp.start, R, e_min, method)
    _check(res, e_min, mdp.name)
    rho = np.maximum(res.x, 0.0).reshape(S, A)
    return LPResult(rho, float(-res.fun), float(-res.ineqlin.marginals[0]), float(R @ res.x),
                    int(res.status), str(res.message), secs)


def policy_from_time_indexed(rho: np.ndarray) -> np.ndarray:
    """``pi[t, s, a] = rho_t[s, a] / sum_a rho_t[s, a]`` (H, S, A); zero-mass (t, s) get action 0."""
    tot = rho.sum(axis=-1, keepdims=True)
    pi = np.divide(rho, tot, out=np.zeros_like(rho), where=tot > 0)
    empty = tot[..., 0] <= 0
    pi[..., 0][empty] = 1.0
    return pi
