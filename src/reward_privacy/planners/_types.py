"""The result type shared by every planner, the seed-skip exception and the feasibility checks."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

PLANNERS = ("mm", "meir", "mmbe", "mm_mix")
METHODS = ("bisection", "primal_dual", "lp", "lp_discounted", "exact")
# Which E- the seed-skip check compares with E_hat: "pi_star" (the anti-reward's own E-, consistent),
# "rho_star" (the authors' check for tau-KL, made with -log(rho* + 1e-8); other anti-rewards use their
# own E-), "none" (no check: the authors' DQFN comparison for tau-KL).
SKIP_CHECKS = ("pi_star", "rho_star", "none")


@dataclasses.dataclass(frozen=True)
class PlanResult:
    """A private (or MEIR) policy and what the observer sees of it.

    planner: one of ``PLANNERS``; policy: ``pi[s, a]`` (S, A) stationary or ``pi[t, s, a]`` (H, S, A);
    state_occupancy (S,) / state_action_occupancy (S, A): the finite-horizon discounted unnormalised
    occupancy the observer is given; expected_return: ``rho_sa . R``; lam: the reward weight lambda;
    e_min: the constraint; anti_reward: its name (None for MEIR); entropy: ``causal_entropy(rho_sa)``;
    diagnostics: floats / ints / strings; modes: the per-mode results of MM^mix (empty otherwise).
    """

    planner: str
    policy: np.ndarray
    state_occupancy: np.ndarray
    state_action_occupancy: np.ndarray
    expected_return: float
    lam: float
    e_min: float
    anti_reward: str | None
    entropy: float
    diagnostics: dict[str, Any]
    modes: tuple[PlanResult, ...] = ()


class SeedSkipped(ValueError):
    """The anti-reward's E- lies above E_hat: the authors skip such a seed (the caller logs it)."""


def checked_e_minus(anti: Any, skip_check: str = "pi_star") -> float:
    """The E- that the seed-skip check uses (see ``SKIP_CHECKS``); NaN for ``"none"``."""
    if skip_check not in SKIP_CHECKS:
        raise ValueError(f"skip_check: {skip_check!r} is unknown; expected one of {SKIP_CHECKS}")
    if skip_check == "none":
        return float("nan")
    if skip_check == "rho_star" and "e_minus_authors_rho" in anti.diagnostics:
        return float(anti.diagnostics["e_minus_authors_rho"])
    return float(anti.e_minus)


def check_anti_reward(ref: Any, anti: Any, seed: int | None = None, skip_check: str = "pi_star") -> None:
    """Raise :class:`SeedSkipped` when the checked E- (``checked_e_minus``) exceeds ``ref.e_hat``."""
    if seed is None:
        seed = anti.diagnostics.get("seed", anti.diagnostics.get("torch_seed"))
    e_minus = checked_e_minus(anti, skip_check)
    if e_minus > float(ref.e_hat):  # NaN (no check) is never above
        raise SeedSkipped(
            f"seed {seed}: anti-reward {anti.name!r} has E- = {e_minus:.6g} > "
            f"E_hat = {float(ref.e_hat):.6g} (check {skip_check!r}); the seed is skipped"
        )


def check_e_min(e_min: float, *, e_star: float, e_low: float | None, what: str) -> None:
    """ValueError unless ``e_low <= e_min <= e_star`` (a 1e-9 relative slack for round-off)."""
    slack = 1e-9 * max(1.0, abs(e_star))
    if not np.isfinite(e_min):
        raise ValueError(f"e_min: {e_min!r} is not finite")
    lo = -np.inf if e_low is None else float(e_low)
    if e_min > e_star + slack or e_min < lo - slack:
        raise ValueError(
            f"e_min: {e_min!r} is outside the feasible range [{lo:.6g}, {e_star:.6g}] for {what} "
            "(from E- of the anti-reward, or -inf, to E*)"
        )
