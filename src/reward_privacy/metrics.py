"""How much of the true reward an observer recovered: Pearson, exact EPIC, and the rollout metric.

References: ``metrics.md`` sections 1-3 and ``original_code.md`` section 8.

- Pearson: the correlation of the state-reward vectors (signed; the MEIR/MM tables use ``|rho|``).
- EPIC (Gleave et al. 2021), exact for tabular rewards: the canonical shaping
  ``C(R)(s, a, s2) = R(s, a, s2) + gamma m(s2) - m(s) - gamma M`` with
  ``m(s) = sum_{a, t} D_A(a) D_S(t) R(s, a, t)`` and ``M = sum_s D_S(s) m(s)``, then the Pearson
  distance ``sqrt((1 - rho) / 2)`` of ``C(R_a)`` and ``C(R_b)`` weighted by a coverage ``D[s, a, s2]``
  (default ``D_S x D_A x D_S``, uniform). A state reward is lifted as ``R[s, a, s2] = R(s)``, an
  (S, A) one as ``R[s, a, s2] = R(s, a)``. For state rewards EPIC equals ``sqrt((1 - rho_{D_S}) / 2)``
  for any gamma > 0.
- Rollout: the true return J of the inverse-temperature-250 soft-optimal policy of the recovered
  reward, normalised ``(J - E_hat) / (E* - E_hat)``; the stored value is clipped to [0, 1] (the
  authors' ``plot.py``), the unclipped value is returned too.
"""

from __future__ import annotations

import numpy as np

from . import solvers
from .mdp import TabularMDP

__all__ = [
    "canonicalize",
    "epic",
    "lift",
    "pearson",
    "pearson_abs",
    "pearson_distance",
    "rollout",
    "score",
]

ROLLOUT_INVERSE_TEMPERATURE = 250.0


# ------------------------------------------------------------------- Pearson
def _weighted_corr(x: np.ndarray, y: np.ndarray, w: np.ndarray | None = None) -> float:
    """Weighted Pearson correlation of two flat arrays; nan when either is constant under ``w``."""
    if w is None:
        w = np.full(x.shape, 1.0 / x.size)
    xc = x - np.sum(w * x)
    yc = y - np.sum(w * y)
    vx, vy = np.sum(w * xc * xc), np.sum(w * yc * yc)
    # A (numerically) constant vector has no correlation; compare to its own scale to catch rounding.
    sx = max(float(np.max(np.abs(x))), 1e-300)
    sy = max(float(np.max(np.abs(y))), 1e-300)
    if vx <= (1e-14 * sx) ** 2 or vy <= (1e-14 * sy) ** 2:
        return float("nan")
    return float(np.clip(np.sum(w * xc * yc) / np.sqrt(vx * vy), -1.0, 1.0))


def _as_vector(name: str, r: np.ndarray) -> np.ndarray:
    a = np.asarray(r, dtype=np.float64)
    if a.ndim != 1 or a.size < 2:
        raise ValueError(f"{name}: shape {a.shape} is not allowed; expected a vector (n,) with n >= 2")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: contains NaN or inf; rewards must be finite")
    return a


def pearson(r: np.ndarray, r2: np.ndarray) -> float:
    """Signed Pearson correlation of two reward vectors (S,) (``scipy.stats.pearsonr``'s statistic).

    nan when either vector is constant.
    """
    a, b = _as_vector("r", r), _as_vector("r2", r2)
    if a.shape != b.shape:
        raise ValueError(f"r2: shape {b.shape} differs from r's {a.shape}; expected equal shapes")
    return _weighted_corr(a, b)


def pearson_abs(r: np.ndarray, r2: np.ndarray) -> float:
    """``|pearson(r, r2)|``: the MEIR/MM tables' metric (an anti-correlated recovery counts as a leak)."""
    return abs(pearson(r, r2))


def pearson_distance(x: np.ndarray, y: np.ndarray, w: np.ndarray | None = None) -> float:
    """``sqrt((1 - rho_w(x, y)) / 2)`` in [0, 1] over arrays of the same shape, weights ``w`` (sum 1)."""
    x, y = np.asarray(x, np.float64).ravel(), np.asarray(y, np.float64).ravel()
    ww = None if w is None else np.asarray(w, np.float64).ravel()
    rho = _weighted_corr(x, y, ww)
    return float(np.sqrt(0.5 * (1.0 - rho)))


# ---------------------------------------------------------------------- EPIC
def lift(r: np.ndarray, n_states: int, n_actions: int) -> np.ndarray:
    """A reward (S,), (S, A) or (S, A, S) as ``R[s, a, s2]`` (S, A, S) (the pre-transition convention)."""
    S, A = int(n_states), int(n_actions)
    R = np.asarray(r, dtype=np.float64)
    if R.shape == (S,):
        return np.broadcast_to(R[:, None, None], (S, A, S))
    if R.shape == (S, A):
        return np.broadcast_to(R[:, :, None], (S, A, S))
    if R.shape == (S, A, S):
        return R
    raise ValueError(f"reward: shape {R.shape} is not allowed; expected ({S},), ({S}, {A}) or ({S}, {A}, {S})")


def _dist(name: str, d: np.ndarray | None, n: int) -> np.ndarray:
    if d is None:
        return np.full(n, 1.0 / n)
    p = np.asarray(d, dtype=np.float64)
    if p.shape != (n,) or not np.all(np.isfinite(p)) or p.min() < 0 or abs(p.sum() - 1.0) > 1e-8:
        raise ValueError(f"{name}: {p.shape} array is not a distribution over {n} elements (>= 0, sum 1)")
    return p


def canonicalize(
    R: np.ndarray, gamma: float, state_dist: np.ndarray | None = None, action_dist: np.ndarray | None = None
) -> np.ndarray:
    """EPIC's canonically shaped reward of ``R[s, a, s2]`` (S, A, S), exact (closed form, no sampling)."""
    R = np.asarray(R, dtype=np.float64)
    S, A = R.shape[0], R.shape[1]
    dS, dA = _dist("state_dist", state_dist, S), _dist("action_dist", action_dist, A)
    m = np.einsum("sat,a,t->s", R, dA, dS)  # m(s) = E_{A, S'} R(s, A, S')
    M = float(dS @ m)
    return R + gamma * m[None, None, :] - m[:, None, None] - gamma * M


def epic(
    ra: np.ndarray,
    rb: np.ndarray,
    *,
    gamma: float = 0.99,
    n_actions: int | None = None,
    state_dist: np.ndarray | None = None,
    action_dist: np.ndarray | None = None,
    coverage: np.ndarray | None = None,
) -> float:
    """Exact EPIC distance between two rewards of shape (S,), (S, A) or (S, A, S) (mixed shapes allowed).

    ``state_dist`` (S,) and ``action_dist`` (A,) are the canonicalisation distributions D_S, D_A
    (uniform by default); ``coverage`` (S, A, S) the Pearson weights (default ``D_S x D_A x D_S``).
    ``n_actions`` is needed only when both rewards are state rewards and a ``coverage`` or
    ``action_dist`` is given (the value does not depend on it otherwise). nan for a reward equivalent
    to zero (e.g. any state reward with gamma = 0).
    """
    a, b = np.asarray(ra, dtype=np.float64), np.asarray(rb, dtype=np.float64)
    for name, x in (("ra", a), ("rb", b)):
        if x.ndim not in (1, 2, 3) or not np.all(np.isfinite(x)):
            raise ValueError(f"{name}: shape {x.shape} or values not allowed; expected a finite (S,), (S, A) or (S, A, S)")
    if a.shape[0] != b.shape[0]:
        raise ValueError(f"rb: {b.shape[0]} states differ from ra's {a.shape[0]}")
    try:
        gamma = float(gamma)
    except (TypeError, ValueError):
        raise ValueError(f"gamma: {gamma!r} is not a number; expected a float in [0, 1]") from None
    if not 0.0 <= gamma <= 1.0:
        raise ValueError(f"gamma: {gamma!r} is outside the allowed range [0, 1]")
    S = a.shape[0]
    A_candidates = {x.shape[1] for x in (a, b) if x.ndim >= 2}
    if n_actions is not None:
        A_candidates.add(int(n_actions))
    if action_dist is not None:
        A_candidates.add(int(np.asarray(action_dist).shape[0]))
    if coverage is not None:
        A_candidates.add(int(np.asarray(coverage).shape[1]))
    if len(A_candidates) > 1:
        raise ValueError(f"n_actions: inconsistent action counts {sorted(A_candidates)} across the inputs")
    A = A_candidates.pop() if A_candidates else 1
    dS, dA = _dist("state_dist", state_dist, S), _dist("action_dist", action_dist, A)
    if coverage is None:
        D = dS[:, None, None] * dA[None, :, None] * dS[None, None, :]
    else:
        D = np.asarray(coverage, dtype=np.float64)
        if D.shape != (S, A, S) or D.min() < 0 or abs(D.sum() - 1.0) > 1e-8:
            raise ValueError(f"coverage: {D.shape} array is not a distribution over ({S}, {A}, {S}) transitions")
    La, Lb = lift(a, S, A), lift(b, S, A)
    Ca, Cb = canonicalize(La, gamma, dS, dA), canonicalize(Lb, gamma, dS, dA)
    for L, C in ((La, Ca), (Lb, Cb)):
        # A reward equivalent to zero (pure shaping, or any state reward at gamma = 0) has no
        # correlation; its canonical form is zero up to rounding relative to the reward's own scale.
        if np.max(np.abs(C)) <= 1e-12 * max(float(np.max(np.abs(L))), 1e-300):
            return float("nan")
    return pearson_distance(Ca, Cb, D)


# ------------------------------------------------------------------- rollout
def rollout(
    mdp: TabularMDP,
    recovered: np.ndarray,
    *,
    e_star: float | None = None,
    e_hat: float | None = None,
    inverse_temperature: float = ROLLOUT_INVERSE_TEMPERATURE,
) -> tuple[float, float]:
    """``(clipped, unclipped)`` normalised true return of the soft-optimal policy of ``recovered``.

    ``recovered`` is (S,) or (S, A). ``J`` is the true return (``mdp.reward``) of
    ``soft_vi(mdp, recovered, inverse_temperature=250)``; the value is ``(J - E_hat) / (E* - E_hat)``
    with E* = ``solvers.optimal_return(mdp)`` and E_hat = ``solvers.baseline_return(mdp)`` unless given;
    the clipped value lies in [0, 1].
    """
    rec = np.asarray(recovered, dtype=np.float64)
    if rec.shape not in ((mdp.n_states,), (mdp.n_states, mdp.n_actions)) or not np.all(np.isfinite(rec)):
        raise ValueError(f"recovered: shape {np.shape(recovered)} or values not allowed; expected a finite (S,) or (S, A)")
    e_star = solvers.optimal_return(mdp) if e_star is None else float(e_star)
    e_hat = solvers.baseline_return(mdp) if e_hat is None else float(e_hat)
    if not e_star > e_hat:
        raise ValueError(f"e_star: {e_star!r} must exceed e_hat {e_hat!r} to normalise a return")
    J = solvers.solve(mdp, rec, inverse_temperature=inverse_temperature).expected_return
    unclipped = (J - e_hat) / (e_star - e_hat)
    return float(np.clip(unclipped, 0.0, 1.0)), float(unclipped)


def score(
    mdp: TabularMDP,
    recovered: np.ndarray,
    *,
    e_star: float | None = None,
    e_hat: float | None = None,
    epic_gamma: float = 0.99,
) -> dict[str, float]:
    """All metrics of a recovered reward against ``mdp.reward``.

    Pearson and EPIC compare state rewards (an (S, A) reward is averaged over actions, as the authors
    do for IQ-Learn); EPIC uses uniform coverage and ``epic_gamma`` (the authors' hard-coded 0.99; the
    value does not depend on it for state rewards). The rollout plans on the full recovered reward.
    Returns ``dict(pearson, pearson_abs, epic, rollout, rollout_unclipped)``.
    """
    rec = np.asarray(recovered, dtype=np.float64)
    if rec.shape not in ((mdp.n_states,), (mdp.n_states, mdp.n_actions)):
        raise ValueError(
            f"recovered: shape {rec.shape} is not allowed; expected ({mdp.n_states},) or ({mdp.n_states}, {mdp.n_actions})"
        )
    r_true = mdp.state_reward
    r_rec = rec if rec.ndim == 1 else rec.mean(axis=1)
    rho = pearson(r_true, r_rec)
    clipped, unclipped = rollout(mdp, rec, e_star=e_star, e_hat=e_hat)
    return {
        "pearson": rho,
        "pearson_abs": abs(rho),
        "epic": epic(r_true, r_rec, gamma=epic_gamma),
        "rollout": clipped,
        "rollout_unclipped": unclipped,
    }
