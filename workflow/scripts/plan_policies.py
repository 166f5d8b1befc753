"""Rule plan: for each algorithm of one (env, seed), solve every constraint point at once (planners.plan_grid).

The algorithms of a group run one after another in this process, each on its own freshly loaded MDP and
reference quantities and its own ``default_rng(seed)``: the same outputs as a job of its own. The MM^mix
algorithms of a group share the modes they have in common (mode i of a seed is the same for every
n_modes > i; ``plan_grid``'s ``mode_cache``), so the 2- to 5-mode mixtures build 5 modes, not 14.

A seed whose anti-reward fails the skip check (E- > E_hat, planners.SeedSkipped; which E- is the
protocol switch ``kl_skip_check``) is not silent: the JSON marker records skipped=true and the reason, and
downstream rules carry it to the tables. Protocol switch ``meir_r0``: ``uniform`` gives MEIR the uniform
policy for r < 0.1 (the authors'). Each point records the plan's diagnostics (lambda, constraint slack,
the exact MM optimum and the gap to it, E- as checked and the anti-reward's own E-).
"""
import sys
import time

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402

from reward_privacy import anti_rewards, planners  # noqa: E402
from reward_privacy.io_utils import load_dataclass, write_json  # noqa: E402
from reward_privacy.mdp import TabularMDP, save_npz  # noqa: E402


def stationary(policy: np.ndarray) -> np.ndarray:
    """(S, A) policy for sampling: a time-varying (H, S, A) one is averaged over t (as the authors do)."""
    p = np.asarray(policy, dtype=np.float64)
    return p.mean(axis=0) if p.ndim == 3 else p


def normalised(e: np.ndarray, base: float, e_star: float) -> np.ndarray:
    """(max(E, base) - base) / (E* - base), clipped to [0, 1] (the authors' exp_rand)."""
    return np.clip((np.maximum(e, base) - base) / (e_star - base), 0.0, 1.0)


def skip(member: dict, meta: dict, exc: Exception) -> None:
    """Write the skip marker (never silent): npz with skipped=1, JSON with the reason."""
    meta.update(skipped=True, reason=str(exc))
    print(f"[plan] SKIPPED {meta['env']} seed {meta['seed']} {meta['algorithm']}: {exc}", file=sys.stderr)
    save_npz(member["npz"], skipped=np.asarray(1))
    write_json(member["meta"], meta)


PLAN_METRICS = ("objective", "exact_objective", "exact_gap", "exact_gap_norm", "below_e_minus", "modes_min_slack")


def plan_metrics(res, span: float, meta: dict) -> dict:
    """Per-point numbers that go into the runs tables: slack (raw and / (E* - base)), E-, exact gap."""
    d = res.diagnostics
    slack = float(d.get("constraint_slack", float(res.expected_return) - float(res.e_min)))
    out = {"constraint_slack": slack, "constraint_slack_norm": slack / span,
           "e_minus": float(meta.get("e_minus", float("nan"))), "e_minus_pi": float(meta.get("e_minus_pi", float("nan")))}
    out.update({k: float(d[k]) if k in d else float("nan") for k in PLAN_METRICS})
    return out


def plan_one(member: dict, mdp_path: str, ref_path: str, mode_cache: dict | None = None) -> None:
    """Plan one algorithm of the group (``member``: env, seed, cfg and the npz / meta output paths;
    ``mode_cache``: the MM^mix modes computed by the group so far, :func:`reward_privacy.planners.plan_grid`)."""
    cfg = member["cfg"]
    algo = cfg["algorithm"]
    seed = int(member["seed"])
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    mdp = TabularMDP.load(mdp_path)
    ref = load_dataclass(ref_path, planners.Reference)
    fractions = np.asarray(cfg["fractions"], dtype=np.float64)
    proto = cfg["protocol"]
    skip_check = proto["kl_skip_check"]
    meta = {"env": member["env"], "algorithm": cfg["key"], "seed": seed, "spec": algo, "protocol": proto,
            "e_star": float(ref.e_star), "e_hat": float(ref.e_hat), "skipped": False, "reason": ""}
    anti = None
    if algo.get("anti_reward") and algo["planner"] != "mm_mix":
        anti = anti_rewards.make(algo["anti_reward"], mdp, ref, rng=rng, **algo.get("anti_reward_params", {}))
        meta["e_minus_pi"] = float(anti.e_minus)
        meta["e_minus"] = planners.checked_e_minus(anti, skip_check)
        for alt in planners.SKIP_CHECKS[:2]:  # would the other check skip this seed? (PROTOCOL.md)
            meta[f"skip_if_{alt}"] = bool(planners.checked_e_minus(anti, alt) > float(ref.e_hat))
        try:
            planners.check_anti_reward(ref, anti, seed=seed, skip_check=skip_check)
        except planners.SeedSkipped as exc:
            return skip(member, meta, exc)
    if algo.get("grid_baseline", "e_hat") == "e_minus":
        if anti is None:
            raise ValueError(f"algorithms.{cfg['key']}.grid_baseline: e_minus needs an anti_reward")
        # the authors' exp_baseline: the E- their skip check computed (kl_skip_check), which replaces E_hat
        base = float(meta["e_minus"]) if np.isfinite(meta["e_minus"]) else float(anti.e_minus)
        e_mins = base + (float(ref.e_star) - base) * fractions
    else:
        base = float(ref.e_hat)
        e_mins = np.asarray(planners.constraint_grid(ref, fractions), dtype=np.float64)
    kwargs = dict(cfg["planning_params"])
    if algo["planner"] in ("mm", "mmbe", "mm_mix"):
        kwargs["method"] = cfg["method"]
        kwargs["skip_check"] = skip_check
    for key in ("beta", "n_modes"):
        if key in algo:
            kwargs[key] = algo[key]
    if algo["planner"] == "mm_mix":
        kwargs["anti_reward"] = algo["anti_reward"]
        kwargs["anti_params"] = dict(algo.get("anti_reward_params", {}))
        kwargs["mode_cache"] = mode_cache  # the group's MM^mix algorithms share their first modes
    elif anti is not None:
        kwargs["anti_reward"] = anti
    try:
        results = planners.plan_grid(mdp, algo["planner"], e_mins, ref=ref, seed=seed, **kwargs)
    except planners.SeedSkipped as exc:  # MM^mix: one of its modes' anti-rewards failed the check
        return skip(member, meta, exc)
    if algo["planner"] == "meir" and proto["meir_r0"] == "uniform":
        results = [planners.meir.uniform_result(mdp, float(e)) if f < 0.1 - 1e-9 else res
                   for f, e, res in zip(fractions, e_mins, results, strict=True)]
    ret = np.array([float(r.expected_return) for r in results])
    save_npz(member["npz"],
             skipped=np.asarray(0),
             fractions=fractions, e_mins=e_mins,
             policy=np.stack([stationary(r.policy) for r in results]),
             state_occupancy=np.stack([np.asarray(r.state_occupancy) for r in results]),
             state_action_occupancy=np.stack([np.asarray(r.state_action_occupancy) for r in results]))
    norm = normalised(ret, base, float(ref.e_star))
    meta.update(base=base, grid_baseline=algo.get("grid_baseline", "e_hat"), points=[
        {"r": float(f), "e_min": float(e), "policy_return_raw": float(x), "policy_return": float(n),
         "lam": float(r.lam) if r.lam is not None else None, "entropy": float(r.entropy),
         **plan_metrics(r, float(ref.e_star) - base, meta), "diagnostics": r.diagnostics}
        for f, e, x, n, r in zip(fractions, e_mins, ret, norm, results, strict=True)])
    write_json(member["meta"], meta)
    print(f"[plan] {member['env']} seed {seed} {cfg['key']}: {len(results)} points, "
          f"returns {np.round(norm, 3).tolist()} ({time.perf_counter() - t0:.1f} s)", file=sys.stderr)


def main(sm) -> None:
    modes: dict = {}
    for member in sm.params.members:
        plan_one(member, sm.input.mdp, sm.input.ref, modes)


main(snakemake)  # noqa: F821
