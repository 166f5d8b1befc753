"""Demonstrations: seeded trajectories of a policy in a tabular MDP, and their empirical occupancy.

Conventions (``original_code.md`` section 6.1, ``metrics.md`` section 4.2):

- A trajectory is ``H`` steps: states ``s_0 .. s_H`` (H+1 observations, as imitation's ``traj.obs``)
  and actions ``a_0 .. a_{H-1}``; ``s_0 ~ mdp.start``, ``a_t ~ pi_t(.|s_t)``, ``s_{t+1} ~ P(.|s_t, a_t)``.
- The empirical occupancy is the mean over trajectories of ``sum_t gamma^t 1[s_t = s]``, over the
  H+1 observations by default (imitation's ``_set_demo_from_trajectories``), or over t < H
  (``terms="H"``, the convention of :func:`reward_privacy.solvers.occupancy`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .mdp import TabularMDP

__all__ = ["OCCUPANCY_TERMS", "Trajectories", "empirical_occupancy", "sample_trajectories"]

OCCUPANCY_TERMS = ("H+1", "H")


@dataclasses.dataclass(frozen=True)
class Trajectories:
    """``n`` sampled trajectories of ``H`` steps.

    states: ``states[i, t]`` the state at step t of trajectory i, shape (n, H+1), int64.
    actions: ``actions[i, t]`` the action taken at step t, shape (n, H), int64.
    """

    states: np.ndarray
    actions: np.ndarray

    @property
    def n(self) -> int:
        return int(self.states.shape[0])

    @property
    def horizon(self) -> int:
        return int(self.actions.shape[1])


def _sample_rows(cdf: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Inverse-CDF sampling: for each row i the first index k with ``cdf[i, k] > u[i]``. (n, K), (n,) -> (n,)."""
    k = (cdf <= u[:, None]).sum(axis=1)
    return np.minimum(k, cdf.shape[1] - 1)  # guards against a last cdf entry of 1 - 1e-16


def _check_policy(mdp: TabularMDP, policy: np.ndarray) -> tuple[np.ndarray, bool]:
    S, A, H = mdp.n_states, mdp.n_actions, mdp.horizon
    pi = np.asarray(policy, dtype=np.float64)
    if pi.shape == (S, A):
        stationary = True
    elif H is not None and pi.shape == (H, S, A):
        stationary = False
    else:
        raise ValueError(f"policy: shape {pi.shape} is not allowed; expected ({S}, {A}) or ({H}, {S}, {A})")
    if not np.all(np.isfinite(pi)) or pi.min() < 0 or np.abs(pi.sum(-1) - 1.0).max() > 1e-6:
        raise ValueError("policy: rows must be probability distributions over actions (>= 0, sum to 1)")
    return pi, stationary


def sample_trajectories(
    mdp: TabularMDP, policy: np.ndarray, n: int, rng: np.random.Generator
) -> Trajectories:
    """Sample ``n`` trajectories of ``mdp.horizon`` steps from ``policy``, vectorised over trajectories.

    ``policy`` is stationary ``pi[s, a]`` (S, A) or time-varying ``pi[t, s, a]`` (H, S, A). Each step
    draws one uniform per trajectory for the action and one for the next state, from ``rng``.
    """
    if mdp.horizon is None:
        raise ValueError(f"horizon: None for MDP {mdp.name!r}; trajectories need a finite horizon")
    if isinstance(n, bool) or int(n) != n or int(n) < 1:
        raise ValueError(f"n: {n!r} is not allowed; expected an int >= 1")
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng: {type(rng).__name__} is not allowed; expected a numpy.random.Generator")
    n, H = int(n), int(mdp.horizon)
    pi, stationary = _check_policy(mdp, policy)
    pi_cdf = np.cumsum(pi, axis=-1)  # (..., S, A)
    P_cdf = np.cumsum(mdp.P, axis=-1)  # (S, A, S2)
    states = np.empty((n, H + 1), dtype=np.int64)
    actions = np.empty((n, H), dtype=np.int64)
    states[:, 0] = _sample_rows(np.broadcast_to(np.cumsum(mdp.start), (n, mdp.n_states)), rng.random(n))
    for t in range(H):
        s = states[:, t]
        cdf_t = pi_cdf[s] if stationary else pi_cdf[t, s]
        a = _sample_rows(cdf_t, rng.random(n))
        actions[:, t] = a
        states[:, t + 1] = _sample_rows(P_cdf[s, a], rng.random(n))
    return Trajectories(states=states, actions=actions)


def empirical_occupancy(mdp: TabularMDP, traj: Trajectories, *, terms: str = "H+1") -> np.ndarray:
    """Mean discounted state counts ``(1/n) sum_i sum_t gamma^t 1[s^i_t = s]``, shape (S,).

    ``terms="H+1"`` sums t = 0..H (all observations, imitation's convention, mass
    ``sum_{t<=H} gamma^t``); ``terms="H"`` sums t < H (mass ``solvers.total_mass(gamma, H)``).
    """
    if terms not in OCCUPANCY_TERMS:
        raise ValueError(f"terms: {terms!r} is not allowed; expected one of {OCCUPANCY_TERMS}")
    st = np.asarray(traj.states)
    if st.ndim != 2 or st.shape[1] < 1:
        raise ValueError(f"traj.states: shape {st.shape} is not allowed; expected (n, H+1)")
    if st.min() < 0 or st.max() >= mdp.n_states:
        raise ValueError(f"traj.states: values outside [0, {mdp.n_states}) for MDP {mdp.name!r}")
    if terms == "H":
        st = st[:, :-1]
    n, T = st.shape
    w = np.broadcast_to(mdp.gamma ** np.arange(T, dtype=np.float64), (n, T))
    return np.bincount(st.ravel(), weights=w.ravel(), minlength=mdp.n_states) / n
