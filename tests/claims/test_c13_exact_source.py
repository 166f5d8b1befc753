"""C13's optimality part reads ``exact_gap_norm``, which ``plan_grid`` (the workflow's plan rule) writes from
the exact Lagrangian solver ``planners.exact.solve``: neither HiGHS nor the bisection itself enters it."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from reward_privacy import anti_rewards, claims, envs, planners
from reward_privacy.planners import exact, lp

SEEDS = (0, 3, 12)  # Frozen Lake 5x5 seeds of the paper profile


def _no_highs(*args, **kwargs):
    raise AssertionError("HiGHS was called")


def _table(plans: dict) -> pd.DataFrame:
    """The mce runs table (long format: lam, policy_return, exact_gap_norm per seed and r) of the plans."""
    rows = [{"env": "frozen_lake_5x5", "algorithm": "mm_tau_kl", "observer": "mce_paper", "seed": seed,
             "r": float(r), "metric": m, "value": float(v)}
            for seed, (_, _, _, out) in plans.items() for r, res in zip(planners.FRACTIONS, out)
            for m, v in (("lam", res.lam), ("policy_return", res.expected_return),
                         ("exact_gap_norm", res.diagnostics["exact_gap_norm"]))]
    return pd.DataFrame(rows, columns=list(claims.RUN_COLUMNS))


def _optimality_verdict(runs: pd.DataFrame) -> str:
    res = claims.rule_c13(claims._clean_tables({"mce": runs}), claims.Settings(n_boot=500))
    (check,) = [c for c in res.checks if c.part == "bisection finds the MM optimum"]
    return check.verdict


@pytest.mark.slow
def test_c13_optimality_reads_the_exact_solver(monkeypatch):
    monkeypatch.setattr(lp, "solve_finite", _no_highs)
    monkeypatch.setattr(lp, "solve_discounted", _no_highs)
    plans = {}
    for seed in SEEDS:  # the bisection MM with tau-KL as the paper profile plans it (plan_grid, authors' output)
        mdp = envs.make("frozen_lake_5x5", seed)
        ref = planners.reference(mdp)
        anti = anti_rewards.make("tau_kl", mdp, ref, rng=seed)
        e_mins = planners.constraint_grid(ref)
        out = planners.plan_grid(mdp, "mm", e_mins, ref=ref, anti_reward=anti, enforce_constraint=False,
                                 skip_check="none")
        opt = exact.solve(mdp, anti.reward, e_mins).objective  # the exact optimum of the same grid
        for res, o in zip(out, opt):
            d = res.diagnostics
            assert d["exact_objective"] == o
            assert d["exact_gap"] == o - float(np.sum(res.state_action_occupancy * anti.reward))
            assert d["exact_gap_norm"] == d["exact_gap"] / d["objective_span"]
        plans[seed] = (mdp, ref, anti, out)
    assert _optimality_verdict(_table(plans)) == claims.HOLDS  # the bisection sits near the optimum

    # the same plans against an exact optimum moved up by 5% of the span: the part must fail
    real = exact.solve

    def shifted(mdp, r_minus, e_mins, **kw):
        res = real(mdp, r_minus, e_mins, **kw)
        span = float(exact.anti_optimum(mdp, r_minus)[1] - np.sum(plans[seed][1].rho_star_sa * r_minus))
        return type(res)(**{**res.__dict__, "objective": res.objective + 0.05 * span})

    monkeypatch.setattr(planners._exact, "solve", shifted)
    for seed, (mdp, ref, anti, out) in plans.items():
        planners.add_exact_gap(mdp, ref, anti.reward, out)  # what plan_grid calls for every MM plan
    assert _optimality_verdict(_table(plans)) == claims.FAILS
