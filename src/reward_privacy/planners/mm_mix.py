"""MM^mix: a uniform mixture of MM policies, one per independently seeded W-1 anti-reward.

Each mode's anti-reward comes from its own seed (``numpy.random.SeedSequence(seed).spawn(n_modes)``), and
every mode is planned at the same E_min. The observer-facing occupancy is the mixture's, the uniform mean
of the modes' occupancies (the authors showed the observer only the last mode: fixed). By the
proposition of the appendix the mixture meets E_min wherever every mode does. ``policy`` is
``policy_from_occupancy(mixture)`` (the state-action view); the per-mode results are in ``modes``.
"""

from __future__ import annotations

import numpy as np

from .. import solvers
from ..mdp import TabularMDP
from ._types import PlanResult


def mode_rngs(seed: int, n_modes: int) -> list[np.random.Generator]:
    """Independent generators for the modes (prefix-stable: mode i is the same for any n_modes > i)."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(int(seed)).spawn(int(n_modes))]


def mixture(mdp: TabularMDP, modes: list[PlanResult], e_min: float, anti_name: str) -> PlanResult:
    """The uniform mixture of per-mode MM results at one E_min."""
    rho = np.mean([m.state_action_occupancy for m in modes], axis=0)
    E = float(solvers.expected_return(rho, mdp.reward_sa))
    diag: dict = {"n_modes": len(modes), "constraint_slack": E - float(e_min),
                  "e_minus_max": max(float(m.diagnostics.get("e_minus", np.nan)) for m in modes),
                  # the modes' own shortfall: a mixture below E_min only inherits it (E is linear in rho)
                  "modes_min_slack": min(float(m.expected_return) - float(e_min) for m in modes)}
    for i, m in enumerate(modes):
        diag[f"mode{i}_lam"] = float(m.lam)
        diag[f"mode{i}_return"] = float(m.expected_return)
        diag[f"mode{i}_entropy"] = float(m.entropy)
    return PlanResult(
        planner="mm_mix", policy=solvers.policy_from_occupancy(rho), state_occupancy=rho.sum(axis=1),
        state_action_occupancy=rho, expected_return=E, lam=float(np.mean([m.lam for m in modes])),
        e_min=float(e_min), anti_reward=anti_name, entropy=float(solvers.causal_entropy(rho)),
        diagnostics=diag, modes=tuple(modes),
    )
