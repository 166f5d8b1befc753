"""Max Misinformation: maximise ``E_pi[r-]`` subject to ``E_pi[R] >= E_min`` (Eq. mm).

The inner planner for a lambda is soft VI at inverse temperature 250 on ``R_new = lambda R + r-``
(Eq. mm_dual with the authors' near-hard planner); ``E(lambda)`` is the return of that time-varying
policy's occupancy. Methods:

- ``bisection``: Algorithm 3 with the authors' constants (lambda in [0, 250], tol 1e-4, n_iter per
  anti-reward: tau-KL 750, W-1 751, f-divergences 101).
- ``primal_dual``: Algorithm 1, projected gradient on the dual,
  ``lambda <- clip(lambda - alpha_k (E(lambda) - E_min), 0, 250)`` with the step
  ``alpha_k = step * 250 / (|E* - E_hat| (1 + n_k))``, ``n_k`` the sign changes of g so far (``step`` =
  0.5, the authors' ``lr_lambda``; the scale makes it unit-free), from lambda = 125; stop at
  ``|g| < tol`` or ``n_iter`` (2000).

Both then make the policy stationary, ``pi = rho_sa / sum_a rho_sa``, and recompute its occupancy: that
is the result (its return can differ slightly from the time-varying policy's; both are in the
diagnostics: ``e_search`` and ``expected_return``).
"""

from __future__ import annotations

import numpy as np

from .. import solvers
from ..mdp import TabularMDP
from ._fast import soft_vi_occupancy
from ._search import LAM_MAX, TOL, SearchResult, bisect_batch, bisect_scalar
from ._types import PlanResult

INVERSE_TEMPERATURE = 250.0
PD_STEP = 0.5
PD_N_ITER = 2000
REPAIR_ITERS = 24


def n_iter_for(anti_name: str) -> int:
    """The authors' evaluation cap per anti-reward family."""
    if anti_name == "tau_kl":
        return 750
    if anti_name.startswith("w1"):
        return 751
    return 101


def evaluate_batch(mdp: TabularMDP, r_minus: np.ndarray, lams: np.ndarray):
    """For lambdas (b,): E (b,), soft-VI policies (b, H, S, A), occupancies rho_sa (b, S, A)."""
    R = mdp.reward_sa
    rew = np.asarray(lams)[:, None, None] * R + r_minus
    pi, rho = soft_vi_occupancy(mdp, rew, INVERSE_TEMPERATURE)
    return solvers.expected_return(rho, R), pi, rho


def evaluate(mdp: TabularMDP, r_minus: np.ndarray, lam: float):
    """Unbatched :func:`evaluate_batch`: (E, policy (H, S, A), rho_sa (S, A))."""
    R = mdp.reward_sa
    pi = solvers.soft_vi(mdp, lam * R + r_minus, inverse_temperature=INVERSE_TEMPERATURE).policy
    rho = solvers.occupancy(mdp, pi, stationary=False).state_action
    return solvers.expected_return(rho, R), pi, rho


def stationary_result(
    mdp: TabularMDP, rho_tv: np.ndarray, *, lam: float, e_min: float, anti_name: str, r_minus: np.ndarray,
    diag: dict, planner: str = "mm",
) -> PlanResult:
    """The authors' output step: ``pi = get_pi(rho_sa)`` and its recomputed occupancy."""
    pi = solvers.policy_from_occupancy(rho_tv)
    occ = solvers.occupancy(mdp, pi, stationary=True)
    E = float(solvers.expected_return(occ.state_action, mdp.reward_sa))
    d = dict(diag)
    d["e_search"] = float(solvers.expected_return(rho_tv, mdp.reward_sa))
    d["objective_search"] = float(np.sum(rho_tv * r_minus))
    d["objective"] = float(np.sum(occ.state_action * r_minus))
    d["constraint_slack"] = E - float(e_min)
    return PlanResult(
        planner=planner, policy=pi, state_occupancy=occ.state, state_action_occupancy=occ.state_action,
        expected_return=E, lam=float(lam), e_min=float(e_min), anti_reward=anti_name,
        entropy=float(solvers.causal_entropy(occ.state_action)), diagnostics=d,
    )


def time_varying_result(
    mdp: TabularMDP, s: SearchResult, *, e_min: float, anti_name: str, r_minus: np.ndarray, diag: dict,
    planner: str = "mm",
) -> PlanResult:
    """The soft-VI time-varying policy at the searched lambda, with the searched occupancy."""
    pi, rho = s.value[1], s.value[2]
    E = float(solvers.expected_return(rho, mdp.reward_sa))
    d = dict(diag)
    d.update({"e_search": E, "objective_search": float(np.sum(rho * r_minus)),
              "objective": float(np.sum(rho * r_minus)), "constraint_slack": E - float(e_min)})
    return PlanResult(
        planner=planner, policy=pi, state_occupancy=rho.sum(axis=1), state_action_occupancy=rho,
        expected_return=E, lam=float(s.lam), e_min=float(e_min), anti_reward=anti_name,
        entropy=float(solvers.causal_entropy(rho)), diagnostics=d,
    )


def stationary_return_batch(mdp: TabularMDP, r_minus: np.ndarray, lams: np.ndarray):
    """For lambdas (b,): the return of the *stationary* policy made from each soft-VI occupancy (b,),
    and the time-varying occupancies rho_sa (b, S, A) it was made from."""
    _, _, rho = evaluate_batch(mdp, r_minus, lams)
    occ = solvers.occupancy(mdp, solvers.policy_from_occupancy(rho), stationary=True)
    return np.asarray(solvers.expected_return(occ.state_action, mdp.reward_sa)), rho


def enforce_stationary_constraint(
    mdp: TabularMDP, r_minus: np.ndarray, e_mins: np.ndarray, lams: np.ndarray, *, n_iter: int = REPAIR_ITERS,
    lam_max: float = LAM_MAX,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Repair the authors' stationary step where it breaks the constraint.

    For each point, bisect lambda on ``[lams, lam_max]`` for the smallest lambda whose stationary policy
    earns ``>= e_min`` (the stationary return grows with lambda up to ties), keeping the feasible end.
    Returns ``(lam (b,), rho_tv (b, S, A), feasible (b,) bool)``; ``feasible`` is False where even
    ``lam_max`` falls short (the caller then keeps the time-varying policy).
    """
    e_mins = np.asarray(e_mins, dtype=np.float64)
    lo = np.asarray(lams, dtype=np.float64).copy()
    hi = np.full_like(lo, lam_max)
    E_hi, rho_hi = stationary_return_batch(mdp, r_minus, hi)
    feasible = E_hi >= e_mins
    for _ in range(int(n_iter)):
        idx = np.flatnonzero(feasible & (hi - lo > 1e-9))
        if idx.size == 0:
            break
        mid = (lo[idx] + hi[idx]) / 2.0
        E_mid, rho_mid = stationary_return_batch(mdp, r_minus, mid)
        ok = E_mid >= e_mins[idx]
        hi[idx[ok]] = mid[ok]
        rho_hi[idx[ok]] = rho_mid[ok]
        lo[idx[~ok]] = mid[~ok]
    return hi, rho_hi, feasible


def _search_diag(s: SearchResult, method: str) -> dict:
    return {"method": method, "iterations": len(s.lams), "converged": int(s.converged), "stalled": int(s.stalled)}


def bisection(mdp: TabularMDP, r_minus: np.ndarray, e_min: float, *, n_iter: int, tol: float = TOL,
              lam_max: float = LAM_MAX) -> SearchResult:
    """The scalar Algorithm 3 (value = (E, policy (H, S, A), rho_sa))."""
    return bisect_scalar(lambda l: evaluate(mdp, r_minus, l), float(e_min), n_iter=n_iter, tol=tol, lam_max=lam_max)


def bisection_grid(mdp: TabularMDP, r_minus: np.ndarray, e_mins: np.ndarray, *, n_iter: int, tol: float = TOL,
                   lam_max: float = LAM_MAX) -> list[SearchResult]:
    """Algorithm 3 in lockstep over a grid of E_min (one batched soft VI per iteration)."""
    return bisect_batch(lambda l: evaluate_batch(mdp, r_minus, l), e_mins, n_iter=n_iter, tol=tol, lam_max=lam_max)


def primal_dual_grid(
    mdp: TabularMDP, r_minus: np.ndarray, e_mins: np.ndarray, *, scale: float, step: float = PD_STEP,
    n_iter: int = PD_N_ITER, tol: float = TOL, lam_max: float = LAM_MAX,
) -> list[SearchResult]:
    """Algorithm 1 (projected dual gradient) for each E_min, in lockstep. ``scale`` = |E* - E_hat|.

    ``lambda <- clip(lambda - alpha_k g, 0, lam_max)``, ``g = E(lambda) - E_min``, with
    ``alpha_k = step * lam_max / (scale * (1 + n_k))`` and ``n_k`` the number of sign changes of g so far
    (the step shrinks each time the iterate overshoots, so it settles on E(lambda) = E_min).
    """
    e_mins = np.asarray(e_mins, dtype=np.float64).reshape(-1)
    B = e_mins.size
    alpha0 = step * lam_max / max(float(scale), 1e-12)
    lam = np.full(B, lam_max / 2.0)
    flips = np.zeros(B)
    g_prev = np.zeros(B)
    active = np.ones(B, dtype=bool)
    lams: list[list[float]] = [[] for _ in range(B)]
    values: list[tuple] = [()] * B
    conv = np.zeros(B, dtype=bool)
    for _ in range(int(n_iter)):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        E, pi, rho = evaluate_batch(mdp, r_minus, lam[idx])
        for j, i in enumerate(idx):
            values[i] = (E[j], pi[j], rho[j])
            lams[i].append(float(lam[i]))
        g = E - e_mins[idx]
        flips[idx] += (g * g_prev[idx]) < 0
        g_prev[idx] = g
        done = np.abs(g) < tol
        conv[idx[done]] = True
        active[idx[done]] = False
        upd = np.clip(lam[idx] - alpha0 / (1.0 + flips[idx]) * g, 0.0, lam_max)
        lam[idx] = np.where(done, lam[idx], upd)
    return [SearchResult(lams[i][-1], values[i], tuple(lams[i]), bool(conv[i]), False) for i in range(B)]


def mm_grid(
    mdp: TabularMDP, r_minus: np.ndarray, e_mins: np.ndarray, *, anti_name: str, method: str = "bisection",
    n_iter: int | None = None, scale: float = 1.0, planner: str = "mm", stationary: bool = True,
    enforce_constraint: bool = True, optimal: np.ndarray | None = None,
) -> list[PlanResult]:
    """MM over a grid of E_min by ``bisection`` or ``primal_dual``.

    ``stationary``: the authors' final ``get_pi`` step. ``enforce_constraint`` (default): where that
    stationary policy falls below E_min, raise lambda until it does not (:func:`enforce_stationary_constraint`),
    or keep the time-varying policy, or (where the search saturated below E_min) the reward-optimal
    time-varying policy ``optimal`` (H, S, A); False reproduces the authors' output exactly (slack in
    diagnostics).
    """
    e_mins = np.asarray(e_mins, dtype=np.float64).reshape(-1)
    if method == "bisection":
        res = bisection_grid(mdp, r_minus, e_mins, n_iter=n_iter or n_iter_for(anti_name))
    elif method == "primal_dual":
        res = primal_dual_grid(mdp, r_minus, e_mins, scale=scale, n_iter=n_iter or PD_N_ITER)
    else:
        raise ValueError(f"method: {method!r} is not a search method; expected 'bisection' or 'primal_dual'")
    if stationary:
        out = [
            stationary_result(mdp, s.value[2], lam=s.lam, e_min=e, anti_name=anti_name, r_minus=r_minus,
                              diag=_search_diag(s, method), planner=planner)
            for s, e in zip(res, e_mins)
        ]
        if not enforce_constraint:
            return out
        # The guarantee holds to the search's own tolerance: repair a shortfall larger than TOL (1e-4).
        bad = np.flatnonzero([o.diagnostics["constraint_slack"] < -TOL for o in out])
        if bad.size == 0:
            return out
        lam_fix, rho_fix, feasible = enforce_stationary_constraint(
            mdp, r_minus, e_mins[bad], np.array([res[i].lam for i in bad]))
        for k, i in enumerate(bad):
            diag = _search_diag(res[i], method) | {"lam_search": float(res[i].lam),
                                                   "slack_authors": float(out[i].diagnostics["constraint_slack"])}
            if feasible[k]:
                out[i] = stationary_result(mdp, rho_fix[k], lam=float(lam_fix[k]), e_min=float(e_mins[i]),
                                           anti_name=anti_name, r_minus=r_minus, diag=diag | {"repair": "lambda"},
                                           planner=planner)
            else:  # no stationary policy of this family meets E_min: keep the searched time-varying one
                out[i] = time_varying_result(mdp, res[i], e_min=float(e_mins[i]), anti_name=anti_name,
                                             r_minus=r_minus, diag=diag | {"repair": "time_varying"},
                                             planner=planner)
                if optimal is not None and out[i].diagnostics["constraint_slack"] < -TOL:
                    out[i] = _optimal_result(mdp, optimal, out[i], diag | {"repair": "optimal"})
        return out
    out = [time_varying_result(mdp, s, e_min=e, anti_name=anti_name, r_minus=r_minus, diag=_search_diag(s, method),
                               planner=planner) for s, e in zip(res, e_mins)]
    if enforce_constraint and optimal is not None:
        out = [_optimal_result(mdp, optimal, o, o.diagnostics | {"repair": "optimal"})
               if o.diagnostics["constraint_slack"] < -TOL else o for o in out]
    return out


def _optimal_result(mdp: TabularMDP, optimal: np.ndarray, res: PlanResult, diag: dict) -> PlanResult:
    """The lambda -> infinity end of Eq. (mm_dual): the reward-optimal policy ``optimal`` (H, S, A), used
    where the search saturates at lam_max below E_min (e.g. E_min = E*)."""
    occ = solvers.occupancy(mdp, optimal, stationary=False)
    E = float(solvers.expected_return(occ.state_action, mdp.reward_sa))
    d = dict(diag)
    d["constraint_slack"] = E - res.e_min
    return PlanResult(
        planner=res.planner, policy=optimal, state_occupancy=occ.state, state_action_occupancy=occ.state_action,
        expected_return=E, lam=float("inf"), e_min=res.e_min, anti_reward=res.anti_reward,
        entropy=float(solvers.causal_entropy(occ.state_action)), diagnostics=d,
    )


def mm(mdp: TabularMDP, r_minus: np.ndarray, e_min: float, *, anti_name: str, n_iter: int | None = None) -> PlanResult:
    """MM at one E_min by the scalar Algorithm 3."""
    s = bisection(mdp, r_minus, e_min, n_iter=n_iter or n_iter_for(anti_name))
    return stationary_result(mdp, s.value[2], lam=s.lam, e_min=e_min, anti_name=anti_name, r_minus=r_minus,
                             diag=_search_diag(s, "bisection"))
