"""Exact MCE-IRL: a one-hot state reward theta (S,), the convex dual solved to convergence.

``metrics.md`` section 4.1: with soft VI at temperature 1 on the reward ``theta(s)``
(``Q[H-1] = theta``, ``Q[t] = theta + gamma P V[t+1]``, ``V[t] = logsumexp_a Q[t]``), the dual

    L(theta) = mu . V_0^theta - theta . D_E

is convex, and its exact gradient is ``D_theta - D_E`` with the learner occupancy over t < H,
``D_theta = sum_{t<H} gamma^t d_t`` (no gamma^H d_H term: that term is imitation's off-by-one). L is
invariant to ``theta + c`` only when ``sum D_E`` equals the learner's mass ``sum_{t<H} gamma^t``; a
demonstration with another mass (e.g. an empirical one over H+1 observations) is rescaled to that mass
first (recorded in ``diagnostics["demo_rescale"]``). A damped Newton method with the exact Hessian
(forward-mode through soft VI and the occupancy; default) or L-BFGS (scipy, ``method="lbfgs"``) runs
until ``max|grad| <= gtol``.
The returned reward is centred (mean 0); any constant is equivalent.

For the occupancy of a MEIR policy ``RL(lambda* r)`` the solution is ``lambda* r + c`` (Theorem 1,
tested); states that the demonstration never visits have no finite optimum (theta -> -inf), and a
deterministic demonstrator has none either: the iteration cap then decides (``converged`` False).
"""

from __future__ import annotations

import weakref
from typing import Any

import numpy as np
from scipy import optimize
from threadpoolctl import threadpool_limits

from .. import solvers
from ..mdp import TabularMDP
from ..progress import NullBar, bar
from ..rollout import Trajectories
from ._mce_kernel import hessian_kernel4, padded_successors, successor_slots
from .base import ObserverResult, check_occupancy, demo_occupancy

__all__ = ["DEFAULTS", "MAX_HESSIAN_BYTES", "METHODS", "check_hessian_budget", "dual", "dual_hessian", "fit",
           "hessian_bytes", "observe"]

DEFAULTS: dict[str, Any] = {"gtol": 1e-9, "max_iter": 200, "l2": 0.0, "method": "newton"}
METHODS = ("newton", "lbfgs")
MIN_CURVATURE = 1e-12  # absolute floor on the damped Hessian's eigenvalues (occupancy units)
MAX_STEP = 20.0  # largest Newton step per coordinate (reward units)
# The exact Hessian's forward-mode pass holds dV_t for every t: (H + 1) (S + 4) S float64. Newton refuses
# an MDP above this budget (4 GiB: S <= ~1600 at H = 200) with a ValueError instead of running out of
# memory; L-BFGS (memory O(H S A)) has no such limit.
MAX_HESSIAN_BYTES = 4 * 2**30


def hessian_bytes(mdp: TabularMDP) -> int:
    """Bytes of the exact Hessian's tangents (H + 1) (S + 4) S float64, the dominant allocation."""
    S, H = mdp.n_states, int(mdp.horizon)
    return 8 * (H + 1) * (S + 4) * S


def check_hessian_budget(mdp: TabularMDP, budget: int | None = None) -> None:
    """ValueError when the exact Hessian of ``mdp`` needs more than ``budget`` bytes (MAX_HESSIAN_BYTES)."""
    budget = MAX_HESSIAN_BYTES if budget is None else int(budget)
    need = hessian_bytes(mdp)
    if need > budget:
        raise ValueError(
            f"method: 'newton' on MDP {mdp.name!r} with S = {mdp.n_states}, H = {mdp.horizon} needs "
            f"{need / 2**30:.1f} GiB for the exact S x S Hessian's tangents ((H + 1) (S + 4) S float64), above "
            f"the budget of {budget / 2**30:.1f} GiB (mce_exact.MAX_HESSIAN_BYTES); use method='lbfgs' (memory O(H S A))"
        )


def dual(mdp: TabularMDP, theta: np.ndarray, demo: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """``(L(theta), grad L = D_theta - D_E, D_theta)`` for a state reward theta (S,), demo D_E (S,).

    One backward soft VI pass and one forward occupancy pass (t < H), numpy float64.
    """
    th = np.asarray(theta, dtype=np.float64)
    vi = solvers.soft_vi(mdp, th, inverse_temperature=1.0)
    D = solvers.occupancy(mdp, vi.policy, stationary=False).state
    f = float(mdp.start @ vi.V[0] - th @ demo)
    return f, D - demo, D


def dual_hessian(mdp: TabularMDP, theta: np.ndarray, demo: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """``(L, grad, Hess)`` with the exact Hessian ``Hess[j, s] = dD_theta(s)/dtheta(j)`` (S, S).

    Forward-mode differentiation along all S directions at once (tangents indexed ``[j, s]``):
    ``dQ_t[j, s, a] = 1[j = s] + gamma sum_s2 P[s, a, s2] dV_{t+1}[j, s2]``,
    ``dV_t = sum_a pi_t dQ_t``, ``dpi_t = pi_t (dQ_t - dV_t)``, and forward
    ``dd_{t+1}[j] = sum_{s,a} (dd_t[j, s] pi_t + d_t[s] dpi_t[j]) P[s, a, .]``, ``Hess = sum_{t<H} gamma^t dd_t``.
    Memory H S^2 (the dV_t) plus H S A: above :data:`MAX_HESSIAN_BYTES` a ValueError
    (:func:`check_hessian_budget`).
    """
    check_hessian_budget(mdp)
    nxt, prob, slots = _successors(mdp)
    if nxt.shape[1] != 4:
        return _dual_hessian_numpy(mdp, theta, demo)
    # at most 4 successors per (s, a) (grid worlds): the compiled kernel, the same recursions (5x faster)
    th = np.asarray(theta, dtype=np.float64)
    vi = solvers.soft_vi(mdp, th, inverse_temperature=1.0)
    D, Hs = hessian_kernel4(nxt, prob, np.ascontiguousarray(vi.policy), np.ascontiguousarray(mdp.start),
                            float(mdp.gamma), slots)
    f = float(mdp.start @ vi.V[0] - th @ demo)
    return f, D - demo, 0.5 * (Hs + Hs.T)


def _dual_hessian_numpy(mdp: TabularMDP, theta: np.ndarray, demo: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """:func:`dual_hessian` in numpy (any P; dense P takes BLAS products)."""
    S, A, H, g = mdp.n_states, mdp.n_actions, int(mdp.horizon), float(mdp.gamma)
    ops = solvers.transition_ops(mdp)  # P V and X P, as CSR products where P is sparse (grid worlds)
    th = np.asarray(theta, dtype=np.float64)
    eye3 = np.eye(S)[:, :, None]  # d theta(s) / d theta(j) broadcast over a: [j, s, a]
    vi = solvers.soft_vi(mdp, th, inverse_temperature=1.0)
    pi, v = vi.policy, vi.V[0]
    dV = np.empty((H + 1, S, S))  # dV[t][j, s]; dV[H] = 0
    dV[H] = 0.0
    keep_dq = H * S * S * A * 8 <= 256 * 2**20  # cache dQ_t for the forward pass when it fits in 256 MiB
    dQs = np.empty((H, S, S, A)) if keep_dq else None
    for t in range(H - 1, -1, -1):
        dQ = eye3 + g * ops.backup(dV[t + 1]).reshape(S, S, A)
        dV[t] = np.einsum("jsa,sa->js", dQ, pi[t])
        if dQs is not None:
            dQs[t] = dQ
    d = mdp.start.copy()
    dd = np.zeros((S, S))
    D = np.zeros(S)
    Hs = np.zeros((S, S))
    gt = 1.0
    for t in range(H):
        D += gt * d
        Hs += gt * dd
        if t + 1 < H:
            dQ = dQs[t] if dQs is not None else eye3 + g * ops.backup(dV[t + 1]).reshape(S, S, A)
            dpi = pi[t] * (dQ - dV[t][:, :, None])
            dsa = dd[:, :, None] * pi[t] + d[None, :, None] * dpi  # [j, s, a]
            dd = ops.push(dsa.reshape(S, S * A))
            d = ops.push((d[:, None] * pi[t]).reshape(S * A))
        gt *= g
    f = float(mdp.start @ v - th @ demo)
    return f, D - demo, 0.5 * (Hs + Hs.T)


_SUCC: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _successors(mdp: TabularMDP) -> tuple[np.ndarray, np.ndarray, int]:
    """The (cached) padded successor lists of ``mdp`` (:func:`padded_successors`) and the number of
    slots the kernel reads (:func:`successor_slots`)."""
    out = _SUCC.get(mdp)
    if out is None:
        nxt, prob = padded_successors(mdp.transitions, n_actions=mdp.n_actions)
        out = _SUCC[mdp] = (nxt, prob, successor_slots(nxt, mdp.n_states))
    return out


def _newton(
    mdp: TabularMDP, demo: np.ndarray, l2: float, gtol: float, max_iter: int, pbar: Any = None
) -> tuple[np.ndarray, int, int]:
    """Damped Newton on the dual: ``(Hess + mu I) step = -grad`` with backtracking (Armijo) on L.

    The constant direction (and states the demonstration never visits) make Hess singular; the
    damping ``mu`` (relative to the largest eigenvalue, adapted) keeps each step a descent step.
    ``pbar`` (a progress bar, optional) advances once per iteration.
    Returns ``(theta, iterations, evaluations)``.
    """
    pbar = NullBar() if pbar is None else pbar
    S = mdp.n_states
    th = np.zeros(S)
    mu = 1e-6
    n_eval = 0
    f, grad, Hs = dual_hessian(mdp, th, demo)
    f, grad, Hs = f + 0.5 * l2 * th @ th, grad + l2 * th, Hs + l2 * np.eye(S)
    n_eval += 1
    it = 0
    for it in range(1, max_iter + 1):
        if np.max(np.abs(grad)) <= gtol:
            break
        w, U = np.linalg.eigh(Hs)
        scale = max(float(w[-1]), MIN_CURVATURE)
        step = -(U @ ((U.T @ grad) / (np.maximum(w, 0.0) + mu * scale + MIN_CURVATURE)))
        big = float(np.max(np.abs(step)))
        if big > MAX_STEP:  # a trust region: directions of no curvature (unvisited states) move slowly
            step *= MAX_STEP / big
        slope = float(grad @ step)
        g_max = float(np.max(np.abs(grad)))
        f_tol = 1e-13 * max(1.0, abs(f))  # L's rounding floor: below it Armijo cannot see a decrease
        t = 1.0
        while True:
            th_new = th + t * step
            f_new, g_new, _ = dual(mdp, th_new, demo)
            f_new += 0.5 * l2 * th_new @ th_new
            n_eval += 1
            if f_new <= f + 1e-4 * t * slope or t < 1e-10:
                break
            if f_new <= f + f_tol and float(np.max(np.abs(g_new + l2 * th_new))) < g_max:
                break  # near the optimum: accept a step that does not raise L and shrinks the gradient
            t *= 0.5
        mu = max(mu * 0.3, 1e-12) if t == 1.0 else min(mu * 10.0, 1.0)
        th = th_new
        f, grad, Hs = dual_hessian(mdp, th, demo)
        f, grad, Hs = f + 0.5 * l2 * th @ th, grad + l2 * th, Hs + l2 * np.eye(S)
        n_eval += 1
        pbar.update(1)
        if t < 1e-10:
            break
    return th, it, n_eval


def fit(
    mdp: TabularMDP, demo: np.ndarray, *, progress: bool = False, **params: Any
) -> tuple[np.ndarray, dict[str, Any]]:
    """Solve the dual for demonstration occupancy ``demo`` (S,). Returns ``(theta (S,), diagnostics)``.

    ``params``: ``method`` ("newton" or "lbfgs"), ``gtol`` (stop at max|grad| <= gtol), ``max_iter``
    (iterations), ``l2`` (an
    optional ``l2/2 |theta|^2`` term, 0 by default: the plain MCE-IRL dual). ``progress`` shows a bar
    of the iterations on standard error.
    """
    cfg = {**DEFAULTS, **params}
    unknown = sorted(set(cfg) - set(DEFAULTS))
    if unknown:
        raise ValueError(f"params: {unknown} unknown for mce_exact; allowed {sorted(DEFAULTS)}")
    if not cfg["gtol"] > 0 or not cfg["l2"] >= 0 or int(cfg["max_iter"]) < 1:
        raise ValueError(f"params: gtol {cfg['gtol']!r} (> 0), l2 {cfg['l2']!r} (>= 0), max_iter {cfg['max_iter']!r} (>= 1)")
    if mdp.horizon is None:
        raise ValueError(f"horizon: None for MDP {mdp.name!r}; exact MCE-IRL here is finite-horizon")
    demo = check_occupancy(mdp, demo, "demo")
    if demo.ndim != 1:
        raise ValueError(f"demo: shape {demo.shape} is not allowed; expected ({mdp.n_states},)")
    mass = solvers.total_mass(mdp.gamma, mdp.horizon)
    rescale = mass / float(demo.sum())
    demo = demo * rescale
    l2 = float(cfg["l2"])

    def fun(th: np.ndarray) -> tuple[float, np.ndarray]:
        f, grad, _ = dual(mdp, th, demo)
        return f + 0.5 * l2 * float(th @ th), grad + l2 * th

    if cfg["method"] not in METHODS:
        raise ValueError(f"method: {cfg['method']!r} is not allowed; expected one of {METHODS}")
    with bar(int(cfg["max_iter"]), f"MCE-IRL exact ({cfg['method']})", progress) as pbar:
        if cfg["method"] == "newton":
            check_hessian_budget(mdp)
            with threadpool_limits(1):  # small products: BLAS threads only contend with other processes
                x, nit, nfev = _newton(mdp, demo, l2, float(cfg["gtol"]), int(cfg["max_iter"]), pbar)
        else:
            res = optimize.minimize(
                fun, np.zeros(mdp.n_states), jac=True, method="L-BFGS-B",
                callback=(lambda _x: pbar.update(1)) if progress else None,
                options={"maxiter": int(cfg["max_iter"]), "gtol": float(cfg["gtol"]), "ftol": 0.0, "maxcor": 30,
                         "maxfun": 4 * int(cfg["max_iter"])},
            )
            x, nit, nfev = res.x, int(res.nit), int(res.nfev)
    theta = x - x.mean()
    _, grad = fun(x)
    gmax = float(np.max(np.abs(grad)))
    diag = {"method": cfg["method"], "n_iter": nit, "n_eval": nfev, "grad_max": gmax,
            "converged": bool(gmax <= 10 * float(cfg["gtol"])), "demo_rescale": float(rescale)}
    return theta, diag


def observe(
    mdp: TabularMDP,
    *,
    state_occupancy: np.ndarray | None = None,
    trajectories: Trajectories | None = None,
    seed: int = 0,
    progress: bool = False,
    **params: Any,
) -> ObserverResult:
    """Exact MCE-IRL on the true state occupancy (S,) or on trajectories (empirical over t < H).

    Deterministic: ``seed`` is accepted for a uniform interface and unused. ``progress``: a bar of
    the iterations on standard error.
    """
    demo = demo_occupancy(mdp, state_occupancy, trajectories, terms="H")
    theta, diag = fit(mdp, demo, progress=progress, **params)
    return ObserverResult("mce_exact", theta, theta.copy(), diag)
