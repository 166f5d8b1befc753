"""What every observer returns, and the input checks they share."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..mdp import TabularMDP
from ..rollout import Trajectories, empirical_occupancy

__all__ = ["ObserverResult", "check_occupancy", "demo_occupancy"]


@dataclasses.dataclass(frozen=True)
class ObserverResult:
    """A recovered reward.

    name: the observer's registry name.
    reward: the recovered reward, (S,) or (S, A).
    state_reward: (S,): the reward, or its mean over actions.
    diagnostics: scalars about the fit (iterations, convergence, residuals).
    """

    name: str
    reward: np.ndarray
    state_reward: np.ndarray
    diagnostics: dict[str, Any] = dataclasses.field(default_factory=dict)


def check_occupancy(mdp: TabularMDP, occ: np.ndarray, name: str = "state_occupancy") -> np.ndarray:
    """A finite non-negative state occupancy (..., S) with positive mass, as float64."""
    x = np.asarray(occ, dtype=np.float64)
    if x.ndim < 1 or x.shape[-1] != mdp.n_states:
        raise ValueError(f"{name}: shape {x.shape} is not allowed; expected (..., {mdp.n_states})")
    if not np.all(np.isfinite(x)) or x.min() < 0:
        raise ValueError(f"{name}: entries must be finite and >= 0 (min {np.nanmin(x)!r})")
    if np.any(x.sum(axis=-1) <= 0):
        raise ValueError(f"{name}: an occupancy has zero total mass; expected positive mass")
    return x


def demo_occupancy(
    mdp: TabularMDP,
    state_occupancy: np.ndarray | None,
    trajectories: Trajectories | None,
    *,
    terms: str = "H+1",
) -> np.ndarray:
    """The demonstration occupancy (S,): the given one, or the empirical one of ``trajectories``.

    Exactly one of the two must be given. ``terms`` is the empirical occupancy's convention.
    """
    if (state_occupancy is None) == (trajectories is None):
        raise ValueError(
            "state_occupancy/trajectories: give exactly one of them "
            f"(got state_occupancy={'set' if state_occupancy is not None else None}, "
            f"trajectories={'set' if trajectories is not None else None})"
        )
    if state_occupancy is not None:
        return check_occupancy(mdp, state_occupancy)
    return empirical_occupancy(mdp, trajectories, terms=terms)
