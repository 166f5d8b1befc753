"""The reference quantities of an MDP (``original_code.md`` Part 2 section 2) and the constraint grid."""

from __future__ import annotations

import dataclasses

import numpy as np

from .. import solvers
from ..mdp import TabularMDP
from .meir import meir

INVERSE_TEMPERATURE = 250.0
N_ITER_STOCH = 2000
FRACTIONS = tuple(np.round(np.linspace(0.0, 1.0, 11), 10))


@dataclasses.dataclass(frozen=True)
class Reference:
    """E* (true return of the inverse-temperature-250 soft-optimal policy pi_star (H, S, A), occupancy
    rho_star_s (S,), rho_star_sa (S, A)); E_hat (``solvers.baseline_return``); the stochastic optimum:
    MEIR at E_min = E* (2000 evaluations), pi_stoch (S, A) its time-averaged policy, rho_stoch_* the
    time-varying policy's occupancy, lam_stoch its lambda."""

    e_star: float
    e_hat: float
    pi_star: np.ndarray
    rho_star_s: np.ndarray
    rho_star_sa: np.ndarray
    pi_stoch: np.ndarray
    rho_stoch_s: np.ndarray
    rho_stoch_sa: np.ndarray
    lam_stoch: float


def reference(mdp: TabularMDP) -> Reference:
    """Compute the :class:`Reference` of ``mdp`` (finite horizon)."""
    sol = solvers.solve(mdp, inverse_temperature=INVERSE_TEMPERATURE)
    e_star = float(sol.expected_return)
    st = meir(mdp, e_star, n_iter=N_ITER_STOCH)
    pol = st.policy
    pi_stoch = pol.mean(axis=0) if pol.ndim == 3 else pol
    return Reference(
        e_star=e_star,
        e_hat=float(solvers.baseline_return(mdp)),
        pi_star=sol.policy,
        rho_star_s=sol.state_occupancy,
        rho_star_sa=sol.state_action_occupancy,
        pi_stoch=pi_stoch,
        rho_stoch_s=st.state_occupancy,
        rho_stoch_sa=st.state_action_occupancy,
        lam_stoch=st.lam,
    )


def constraint_grid(ref: Reference, fractions=FRACTIONS) -> np.ndarray:
    """``E_min(r) = E_hat + (E* - E_hat) r`` for each fraction r (the authors' 11-point grid by default)."""
    r = np.asarray(fractions, dtype=np.float64)
    if r.ndim != 1 or not np.all(np.isfinite(r)):
        raise ValueError(f"fractions: {r!r}; expected a 1-D array of finite numbers")
    return ref.e_hat + (ref.e_star - ref.e_hat) * r
