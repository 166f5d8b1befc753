"""Batched finite-horizon soft VI and occupancy for the lambda searches.

A thin composition of ``solvers.soft_vi`` and ``solvers.occupancy`` (which apply a sparse P as CSR and
run BLAS single-threaded); kept as one call so the searches read ``pi, rho = soft_vi_occupancy(...)``.
"""

from __future__ import annotations

import numpy as np

from .. import solvers
from ..mdp import TabularMDP


def soft_vi_occupancy(mdp: TabularMDP, reward: np.ndarray, inverse_temperature: float):
    """For rewards (b, S, A): time-varying soft-VI policies (b, H, S, A) and their rho_sa (b, S, A)."""
    pi = solvers.soft_vi(mdp, np.asarray(reward, dtype=np.float64), inverse_temperature=inverse_temperature).policy
    return pi, solvers.occupancy(mdp, pi, stationary=False).state_action
