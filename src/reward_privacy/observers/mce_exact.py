"""Exact MCE-IRL: a one-hot state reward theta (S,), the convex dual solved to convergence.

``metrics.md`` section 4.1: with soft VI at temperature 1 on the reward ``theta(s)``
(``Q[H-1] = theta``, ``Q[t] = theta + gamma P V[t+1]``, ``V[t] = logsumexp_a Q[t]``), the dual

    L(theta) = mu . V_0^theta - theta . D_E

is convex, and its exact gradient is ``D_theta - D_E`` with the learner occupancy over t < H,
``D_theta = sum_{t<H} gamma^t d_t`` (no gamma^H d_H term: that term is imitation's off-by-one). L is
invariant to ``theta + c`` only when ``sum D_E`` equals the learner's mass ``sum_{t<H} gamma^t``; a
demonstration with another mass (e.g. an empirical one over H+1 observations) is rescaled to that mass
first (recorded in ``diagnostics["demo_rescale"]``). L-BFGS (scipy) runs until ``max|grad| <= gtol``.
The returned reward is centred (mean 0); any constant is equivalent.

For the occupancy of a MEIR policy ``RL(lambda* r)`` the solution is ``lambda* r + c`` (Theorem 1,
tested); states that the demonstration never visits have no finite optimum (theta -> -inf), and a
deterministic demonstrator has none either: the iteration cap then decides (``converged`` False).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import optimize

from .. import solvers
from ..mdp import TabularMDP
from ..rollout import Trajectories
from .base import ObserverResult, check_occupancy, demo_occupancy

__all__ = ["DEFAULTS", "dual", "fit", "observe"]

DEFAULTS: dict[str, Any] = {"gtol": 1e-9, "max_iter": 20_000, "l2": 0.0}


def dual(mdp: TabularMDP, theta: np.ndarray, demo: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """``(L(theta), grad L = D_theta - D_E, D_theta)`` for a state reward theta (S,), demo D_E (S,).

    One backward soft VI pass and one forward occupancy pass (t < H), numpy float64.
    """
    S, A, H, g = mdp.n_states, mdp.n_actions, int(mdp.horizon), float(mdp.gamma)
    Pf = mdp.P.reshape(S * A, S)
    th = np.asarray(theta, dtype=np.float64)
    pi = np.empty((H, S, A))
    v = None
    for t in range(H - 1, -1, -1):
        q = np.broadcast_to(th[:, None], (S, A)) if v is None else th[:, None] + g * (Pf @ v).reshape(S, A)
        m = q.max(axis=1, keepdims=True)
        z = np.exp(q - m)
        zs = z.sum(axis=1, keepdims=True)
        v = m[:, 0] + np.log(zs[:, 0])
        pi[t] = z / zs
    d = mdp.start.copy()
    D = np.zeros(S)
    gt = 1.0
    for t in range(H):
        D += gt * d
        if t + 1 < H:
            d = (d[:, None] * pi[t]).reshape(S * A) @ Pf
        gt *= g
    f = float(mdp.start @ v - th @ demo)
    return f, D - demo, D


def fit(mdp: TabularMDP, demo: np.ndarray, **params: Any) -> tuple[np.ndarray, dict[str, Any]]:
    """Solve the dual for demonstration occupancy ``demo`` (S,). Returns ``(theta (S,), diagnostics)``.

    ``params``: ``gtol`` (stop at max|grad| <= gtol), ``max_iter`` (L-BFGS iterations), ``l2`` (an
    optional ``l2/2 |theta|^2`` term, 0 by default: the plain MCE-IRL dual).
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

    res = optimize.minimize(
        fun, np.zeros(mdp.n_states), jac=True, method="L-BFGS-B",
        options={"maxiter": int(cfg["max_iter"]), "gtol": float(cfg["gtol"]), "ftol": 0.0, "maxcor": 30,
                 "maxfun": 4 * int(cfg["max_iter"])},
    )
    theta = res.x - res.x.mean()
    _, grad = fun(res.x)
    gmax = float(np.max(np.abs(grad)))
    diag = {"n_iter": int(res.nit), "n_eval": int(res.nfev), "grad_max": gmax,
            "converged": bool(gmax <= 10 * float(cfg["gtol"])), "demo_rescale": float(rescale)}
    return theta, diag


def observe(
    mdp: TabularMDP,
    *,
    state_occupancy: np.ndarray | None = None,
    trajectories: Trajectories | None = None,
    seed: int = 0,
    **params: Any,
) -> ObserverResult:
    """Exact MCE-IRL on the true state occupancy (S,) or on trajectories (empirical over t < H).

    Deterministic: ``seed`` is accepted for a uniform interface and unused.
    """
    demo = demo_occupancy(mdp, state_occupancy, trajectories, terms="H")
    theta, diag = fit(mdp, demo, **params)
    return ObserverResult("mce_exact", theta, theta.copy(), diag)
