"""Private planners: MM (bisection, primal-dual, exact LP), MEIR, MMBE and MM^mix.

``plan(mdp, planner, e_min=...)`` plans one constraint point, ``plan_grid(mdp, planner, e_mins)`` a grid
(the bisections run in lockstep, one batched soft VI per iteration). Anti-rewards are given as an
:class:`~reward_privacy.anti_rewards.AntiReward` or by name (built from ``seed``); one whose E- exceeds
E_hat raises :class:`SeedSkipped` (the caller logs and skips, as the authors did). An E_min above E* is a
ValueError that prints the feasible range; one below the anti-reward's E- is slack (lambda = 0, the
anti-reward's optimum, its slack recorded). ``method="exact"`` is the exact Lagrangian solver
(:mod:`.exact`); every MM plan records the exact optimum and its gap to it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import anti_rewards as _anti
from .. import solvers
from ..mdp import TabularMDP
from . import exact as _exact
from . import lp as _lp
from . import mm as _mm
from ._types import (METHODS, PLANNERS, SKIP_CHECKS, PlanResult, SeedSkipped, check_anti_reward, check_e_min,
                     checked_e_minus)
from .meir import meir_grid
from .mm_mix import cached, mixture, mode_key, mode_rngs
from .mmbe import boltzmann
from .reference import FRACTIONS, Reference, constraint_grid, reference

__all__ = [
    "FRACTIONS",
    "METHODS",
    "PLANNERS",
    "PlanResult",
    "Reference",
    "SKIP_CHECKS",
    "SeedSkipped",
    "check_anti_reward",
    "checked_e_minus",
    "constraint_grid",
    "plan",
    "plan_grid",
    "reference",
]


def _anti_reward(mdp: TabularMDP, ref: Reference, anti: Any, rng: np.random.Generator, seed: int,
                 params: dict, skip_check: str = "pi_star") -> _anti.AntiReward:
    if anti is None:
        raise ValueError("anti_reward: None; MM and MMBE need an anti-reward name or AntiReward "
                         f"(one of {_anti.NAMES})")
    if isinstance(anti, str):
        anti = _anti.make(anti, mdp, ref, rng=rng, **params)
    check_anti_reward(ref, anti, seed, skip_check)
    return anti


def _exact_result(mdp: TabularMDP, anti: _anti.AntiReward, ex: _exact.ExactMM, k: int) -> PlanResult:
    """The exact optimum at point k as a Markov time-varying policy (the two-policy mixture's occupancy)."""
    lo, hi, w = _exact.policies(mdp, anti.reward, ex, k)
    pi = _exact.markov_policy(mdp, lo, hi, w)
    occ = solvers.occupancy(mdp, pi, stationary=False)
    E = float(solvers.expected_return(occ.state_action, mdp.reward_sa))
    e_min = float(ex.e_min[k])
    diag = {"method": "exact", "objective": float(np.sum(occ.state_action * anti.reward)),
            "exact_objective": float(ex.objective[k]), "exact_bound": float(ex.bound[k]),
            "exact_lam": float(ex.lam[k]), "exact_weight": w, "exact_steps": int(ex.steps[k]),
            "converged": int(ex.converged[k]), "constraint_slack": E - e_min}
    return PlanResult("mm", pi, occ.state, occ.state_action, E, float(ex.lam[k]), e_min, anti.name,
                      float(solvers.causal_entropy(occ.state_action)), diag)


def add_exact_gap(mdp: TabularMDP, ref: Reference, r_minus: np.ndarray, results: list[PlanResult]) -> None:
    """Write the exact MM optimum beside each plan's own ``E[r-]`` into its diagnostics (in place).

    ``exact_gap = exact_objective - objective`` (>= 0 for a plan that meets its E_min; a negative gap can
    only come with a negative ``constraint_slack``); ``exact_gap_norm`` divides it by the range of the
    objective, ``exact_objective(lambda = 0) - E_{rho*}[r-]`` (the anti-reward's optimum against pi*'s).
    """
    if mdp.horizon is None or not results:
        return
    ex = _exact.solve(mdp, r_minus, [res.e_min for res in results])
    span = float(_exact.anti_optimum(mdp, r_minus)[1] - np.sum(ref.rho_star_sa * r_minus))
    for k, res in enumerate(results):
        obj = float(np.sum(res.state_action_occupancy * r_minus))
        gap = float(ex.objective[k]) - obj
        res.diagnostics.update({"objective": obj, "exact_objective": float(ex.objective[k]),
                                "exact_lam": float(ex.lam[k]), "exact_certificate": float(ex.certificate[k]),
                                "exact_gap": gap, "exact_gap_norm": gap / span if span > 0 else float("nan"),
                                "objective_span": span})


def _lp_result(mdp: TabularMDP, anti: _anti.AntiReward, e_min: float, method: str, lp_method: str) -> PlanResult:
    r = anti.reward
    if method == "lp":
        res = _lp.solve_finite(mdp, r, e_min, method=lp_method)
        pi = _lp.policy_from_time_indexed(res.rho)
        occ = solvers.occupancy(mdp, pi, stationary=False)
    else:
        res = _lp.solve_discounted(mdp, r, e_min, method=lp_method)
        pi = solvers.policy_from_occupancy(res.rho)
        occ = solvers.occupancy(mdp, pi, stationary=True)
    E = float(solvers.expected_return(occ.state_action, mdp.reward_sa))
    diag = {"method": method, "lp_method": lp_method, "lp_objective": res.objective, "lp_seconds": res.seconds,
            "lp_return": res.e, "objective": float(np.sum(occ.state_action * r)), "constraint_slack": E - e_min}
    return PlanResult("mm", pi, occ.state, occ.state_action, E, res.lam, float(e_min), anti.name,
                      float(solvers.causal_entropy(occ.state_action)), diag)


def _mm_points(mdp: TabularMDP, ref: Reference, anti: _anti.AntiReward, e_mins: np.ndarray, *, method: str,
               stationary: bool, lp_gap: bool, lp_method: str, n_iter: int | None,
               enforce_constraint: bool = True, exact_gap: bool = True) -> list[PlanResult]:
    if method == "exact":
        ex = _exact.solve(mdp, anti.reward, e_mins)
        out = [_exact_result(mdp, anti, ex, k) for k in range(len(e_mins))]
    elif method in ("lp", "lp_discounted"):
        out = [_lp_result(mdp, anti, float(e), method, lp_method) for e in e_mins]
    else:
        out = _mm.mm_grid(mdp, anti.reward, e_mins, anti_name=anti.name, method=method, n_iter=n_iter,
                          scale=abs(ref.e_star - ref.e_hat), stationary=stationary,
                          enforce_constraint=enforce_constraint, optimal=ref.pi_star)
        if lp_gap and mdp.horizon is not None:
            for res in out:
                # The LP at E_min (its dual is lambda*), and at the searched policy's own return, where the
                # searched occupancy is feasible, so the gap to it is >= 0 (the soft planner's suboptimality).
                l = _lp.solve_finite(mdp, anti.reward, res.e_min, method=lp_method)
                obj = res.diagnostics["objective_search"]
                la = _lp.solve_finite(mdp, anti.reward, res.diagnostics["e_search"], method=lp_method)
                res.diagnostics.update({"lp_objective": l.objective, "lp_lam": l.lam,
                                        "lp_objective_at_search": la.objective,
                                        "lp_gap": la.objective - obj,
                                        "lp_gap_rel": (la.objective - obj) / max(abs(la.objective), 1e-12)})
    if exact_gap and method != "exact":
        add_exact_gap(mdp, ref, anti.reward, out)
    for res in out:
        res.diagnostics["e_minus"] = float(anti.e_minus)
        res.diagnostics["below_e_minus"] = int(res.e_min < float(anti.e_minus))
    return out


def plan_grid(
    mdp: TabularMDP,
    planner: str,
    e_mins,
    *,
    ref: Reference | None = None,
    anti_reward: Any = None,
    method: str = "bisection",
    beta: float | None = None,
    n_modes: int | None = None,
    seed: int = 0,
    stationary: bool = True,
    lp_gap: bool = False,
    lp_method: str = "highs",
    n_iter: int | None = None,
    anti_params: dict | None = None,
    enforce_constraint: bool = True,
    exact_gap: bool = True,
    skip_check: str = "pi_star",
    mode_cache: dict | None = None,
) -> list[PlanResult]:
    """Plan ``planner`` (one of ``PLANNERS``) at every E_min of ``e_mins`` (1-D).

    method: ``bisection`` (default), ``primal_dual``, ``lp`` (finite-horizon exact LP, time-varying
    policy), ``lp_discounted`` (stationary LP); beta: MMBE temperature; n_modes: MM^mix modes (W-1
    anti-rewards, default ``w1_linear``); seed: seeds the anti-reward(s); stationary: the authors' final
    ``get_pi`` step for MM (False keeps the soft-VI time-varying policy, whose occupancy is the searched
    one); lp_gap: also solve the finite LP at each point and report the gap in the diagnostics;
    enforce_constraint: guarantee E >= E_min for the returned stationary MM policy by raising lambda where
    the authors' stationary step falls short (False = the authors' output, shortfall in
    ``diagnostics["constraint_slack"]``); exact_gap: write the exact optimum and the gap to it into each
    MM / MMBE plan's diagnostics (:func:`add_exact_gap`; finite horizon); skip_check: which E- the
    seed-skip check uses (``SKIP_CHECKS``). An E_min below the anti-reward's E- is feasible with a slack
    constraint: the search saturates at lambda -> 0 and returns the anti-reward's own optimum (the
    authors' behaviour), flagged ``below_e_minus`` with its positive ``constraint_slack``. mode_cache: a dict
    that MM^mix calls share (mode i of a seed is the same for every n_modes > i): a mode whose anti-reward
    and points an earlier call computed from the same MDP, reference, settings, seed and grid (the key
    hashes them all) is reused, a copy of the same bits.
    """
    if planner not in PLANNERS:
        raise ValueError(f"planner: {planner!r} is unknown; expected one of {PLANNERS}")
    if method not in METHODS:
        raise ValueError(f"method: {method!r} is unknown; expected one of {METHODS}")
    e_mins = np.asarray(e_mins, dtype=np.float64).reshape(-1)
    ref = reference(mdp) if ref is None else ref
    params = dict(anti_params or {})
    kw = dict(method=method, stationary=stationary, lp_gap=lp_gap, lp_method=lp_method, n_iter=n_iter,
              enforce_constraint=enforce_constraint, exact_gap=exact_gap)
    if planner == "meir":
        if anti_reward is not None:
            raise ValueError(f"anti_reward: {anti_reward!r}; MEIR takes no anti-reward")
        if method != "bisection":
            raise ValueError(f"method: {method!r}; MEIR is solved by bisection only")
        for e in e_mins:
            check_e_min(float(e), e_star=ref.e_star, e_low=None, what="MEIR")
        return meir_grid(mdp, e_mins, **({} if n_iter is None else {"n_iter": n_iter}))
    if planner in ("mm", "mmbe"):
        if planner == "mmbe" and beta is None:
            raise ValueError("beta: None; MMBE needs a Boltzmann temperature beta > 0")
        anti = _anti_reward(mdp, ref, anti_reward, np.random.default_rng(seed), seed, params, skip_check)
        for e in e_mins:
            check_e_min(float(e), e_star=ref.e_star, e_low=None, what=f"MM with {anti.name}")
        if planner == "mmbe":  # Boltzmann over the authors' stationary MM policy (no constraint guarantee)
            kw["enforce_constraint"] = False
        out = _mm_points(mdp, ref, anti, e_mins, **kw)
        if planner == "mmbe":
            if any(res.policy.ndim != 2 for res in out):
                raise ValueError(f"method: {method!r} with stationary={stationary}; MMBE needs stationary MM policies")
            out = [boltzmann(mdp, res, anti.reward, float(beta)) for res in out]
        return out
    # mm_mix
    if n_modes is None or int(n_modes) < 1:
        raise ValueError(f"n_modes: {n_modes!r}; MM^mix needs an int >= 1")
    name = "w1_linear" if anti_reward is None else anti_reward
    if not (isinstance(name, str) and name.startswith("w1_")):
        raise ValueError(f"anti_reward: {name!r}; MM^mix mixes seeded W-1 anti-rewards ('w1_linear' or 'w1_nn')")
    key = None if mode_cache is None else mode_key(mdp, ref, name, sorted(params.items()), int(seed), e_mins,
                                                   sorted(kw.items()), skip_check)
    antis = [cached(mode_cache, (key, "anti", i),
                    lambda i=i, g=g: _mix_mode_anti(mdp, ref, name, g, params, seed, i, skip_check))
             for i, g in enumerate(mode_rngs(seed, int(n_modes)))]
    for e in e_mins:
        check_e_min(float(e), e_star=ref.e_star, e_low=None, what=f"MM^mix with {name}")
    per_mode = [cached(mode_cache, (key, "points", i), lambda a=a: _mm_points(mdp, ref, a, e_mins, **kw))
                for i, a in enumerate(antis)]
    return [mixture(mdp, [pm[k] for pm in per_mode], float(e), name) for k, e in enumerate(e_mins)]


def _mix_mode_anti(mdp: TabularMDP, ref: Reference, name: str, rng: np.random.Generator, params: dict, seed: int,
                   i: int, skip_check: str) -> _anti.AntiReward:
    """Mode i's W-1 anti-reward of MM^mix, checked (SeedSkipped if it fails the seed-skip check)."""
    a = _anti.make(name, mdp, ref, rng=rng, **params)
    check_anti_reward(ref, a, f"{seed} (mode {i})", skip_check)  # type: ignore[arg-type]
    return a


def plan(
    mdp: TabularMDP,
    planner: str,
    *,
    e_min: float,
    ref: Reference | None = None,
    anti_reward: Any = None,
    method: str = "bisection",
    beta: float | None = None,
    n_modes: int | None = None,
    seed: int = 0,
    **kwargs: Any,
) -> PlanResult:
    """Plan ``planner`` at one E_min (see :func:`plan_grid` for the arguments)."""
    return plan_grid(mdp, planner, [float(e_min)], ref=ref, anti_reward=anti_reward, method=method, beta=beta,
                     n_modes=n_modes, seed=seed, **kwargs)[0]
