"""Rule plan: solve every constraint point of one (env, seed, algorithm) at once (planners.plan_grid).

A seed whose anti-reward fails the paper's check (E- > E_hat, planners.SeedSkipped) is not silent: the
JSON marker records skipped=true and the reason, and downstream rules carry it to the tables.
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


def skip(sm, meta: dict, exc: Exception) -> None:
    """Write the skip marker (never silent): npz with skipped=1, JSON with the reason."""
    meta.update(skipped=True, reason=str(exc))
    print(f"[plan] SKIPPED {meta['env']} seed {meta['seed']} {meta['algorithm']}: {exc}", file=sys.stderr)
    save_npz(sm.output.npz, skipped=np.asarray(1))
    write_json(sm.output.meta, meta)


def main(sm) -> None:
    cfg = sm.params.cfg
    algo = cfg["algorithm"]
    seed = int(sm.wildcards.seed)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    mdp = TabularMDP.load(sm.input.mdp)
    ref = load_dataclass(sm.input.ref, planners.Reference)
    fractions = np.asarray(cfg["fractions"], dtype=np.float64)
    meta = {"env": sm.wildcards.env, "algorithm": cfg["key"], "seed": seed, "spec": algo,
            "e_star": float(ref.e_star), "e_hat": float(ref.e_hat), "skipped": False, "reason": ""}
    anti = None
    if algo.get("anti_reward") and algo["planner"] != "mm_mix":
        anti = anti_rewards.make(algo["anti_reward"], mdp, ref, rng=rng, **algo.get("anti_reward_params", {}))
        meta["e_minus"] = float(anti.e_minus)
        try:
            planners.check_anti_reward(ref, anti, seed=seed)
        except planners.SeedSkipped as exc:
            return skip(sm, meta, exc)
    if algo.get("grid_baseline", "e_hat") == "e_minus":
        if anti is None:
            raise ValueError(f"algorithms.{cfg['key']}.grid_baseline: e_minus needs an anti_reward")
        base = float(anti.e_minus)
        e_mins = base + (float(ref.e_star) - base) * fractions
    else:
        base = float(ref.e_hat)
        e_mins = np.asarray(planners.constraint_grid(ref, fractions), dtype=np.float64)
    kwargs = dict(cfg["planning_params"])
    if algo["planner"] in ("mm", "mmbe", "mm_mix"):
        kwargs["method"] = cfg["method"]
    for key in ("beta", "n_modes"):
        if key in algo:
            kwargs[key] = algo[key]
    if algo["planner"] == "mm_mix":
        kwargs["anti_reward"] = algo["anti_reward"]
        kwargs["anti_params"] = dict(algo.get("anti_reward_params", {}))
    elif anti is not None:
        kwargs["anti_reward"] = anti
    try:
        results = planners.plan_grid(mdp, algo["planner"], e_mins, ref=ref, seed=seed, **kwargs)
    except planners.SeedSkipped as exc:  # MM^mix: one of its modes' anti-rewards failed the check
        return skip(sm, meta, exc)
    ret = np.array([float(r.expected_return) for r in results])
    save_npz(sm.output.npz,
             skipped=np.asarray(0),
             fractions=fractions, e_mins=e_mins,
             policy=np.stack([stationary(r.policy) for r in results]),
             state_occupancy=np.stack([np.asarray(r.state_occupancy) for r in results]),
             state_action_occupancy=np.stack([np.asarray(r.state_action_occupancy) for r in results]))
    norm = normalised(ret, base, float(ref.e_star))
    meta.update(base=base, grid_baseline=algo.get("grid_baseline", "e_hat"), points=[
        {"r": float(f), "e_min": float(e), "policy_return_raw": float(x), "policy_return": float(n),
         "lam": float(r.lam) if r.lam is not None else None, "entropy": float(r.entropy),
         "diagnostics": r.diagnostics}
        for f, e, x, n, r in zip(fractions, e_mins, ret, norm, results, strict=True)])
    write_json(sm.output.meta, meta)
    print(f"[plan] {sm.wildcards.env} seed {seed} {cfg['key']}: {len(results)} points, "
          f"returns {np.round(norm, 3).tolist()} ({time.perf_counter() - t0:.1f} s)", file=sys.stderr)


main(snakemake)  # noqa: F821
