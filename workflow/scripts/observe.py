"""Rule observe: fit one observer to all constraint points of a policy file and score the rewards.

mce_paper on the true occupancy uses observers.mce_paper.fit_batch (all points in one batch); the other
observers run point by point. Per-run values: pearson (signed), pearson_abs, epic, rollout (clipped),
rollout_unclipped; the fit's diagnostics fit_n_iter, fit_converged (its own stopping rule met: 1 / 0),
fit_grad_norm (the last gradient's L2 norm; mce_exact: its max-abs gradient); and the private policy's
own return, e_min, r, entropy, lambda and plan diagnostics (constraint slack, exact gap, E-).
"""
import sys
import time

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402

from reward_privacy import metrics, observers, planners, rollout  # noqa: E402
from reward_privacy.io_utils import load_dataclass, read_json, write_json  # noqa: E402
from reward_privacy.mdp import TabularMDP, load_npz  # noqa: E402


NAN = float("nan")
POINT_KEYS = ("r", "e_min", "policy_return", "policy_return_raw", "entropy", "lam", "constraint_slack",
              "constraint_slack_norm", "e_minus", "e_minus_pi", "objective", "exact_objective", "exact_gap",
              "exact_gap_norm", "below_e_minus")


def _fit_info(fit, i):
    """Diagnostics of run i of an mce_paper BatchFit."""
    return {"fit_n_iter": float(fit.n_iter[i]), "fit_converged": float(bool(fit.converged[i])),
            "fit_grad_norm": float(fit.grad_norm[i])}


def _diag_info(d):
    """Diagnostics of one ObserverResult (mce_exact: n_iter, converged, grad_max; iq_learn: n_updates)."""
    return {"fit_n_iter": float(d.get("n_iter", d.get("n_updates", NAN))),
            "fit_converged": float(d["converged"]) if "converged" in d else NAN,
            "fit_grad_norm": float(d.get("grad_norm", d.get("grad_max", NAN)))}


def recover(sm, cfg, mdp, pol, seed):
    """Recovered rewards with the fit's diagnostics, one per constraint point: list of ((S,) or (S, A), dict).

    mce_paper (true occupancy) and iq_learn (sampled demonstrations) are fitted in one batch over the
    points; the other observers point by point. Demonstrations for point i use default_rng([seed, i]).
    """
    name, n_demos = cfg["key"], cfg["n_demos"]
    occ = pol["state_occupancy"]  # (B, S)
    B = occ.shape[0]
    trajs = None
    if n_demos is not None:
        trajs = [rollout.sample_trajectories(mdp, pol["policy"][i], int(n_demos), np.random.default_rng([seed, i]))
                 for i in range(B)]
    if name == "mce_paper" and trajs is None:
        from reward_privacy.observers import mce_paper

        fit = mce_paper.fit_batch_info(mdp, occ, [seed] * B, **cfg["params"])
        return [(fit.rewards[i], _fit_info(fit, i)) for i in range(B)]
    if name in ("irl_max", "irl_random") and trajs is None and cfg["params"].get("irl", "mce_paper") == "mce_paper":
        # deception_aware.observe point by point, with the MCE-IRL fits batched over the points
        from reward_privacy.observers import deception_aware, mce_paper

        p = dict(cfg["params"])
        p.pop("irl", None)
        filt = {k: p.pop(k) for k in ("percentile", "renormalise") if k in p}
        strategy = name[len("irl_"):]
        demos = [deception_aware.filter_occupancy(
            mdp, deception_aware.demo_occupancy(mdp, occ[i], None, terms="H+1"), strategy,
            np.random.default_rng(seed), **filt)[0] for i in range(B)]
        fit = mce_paper.fit_batch_info(mdp, np.stack(demos), [seed] * B, **p)
        return [(fit.rewards[i], _fit_info(fit, i)) for i in range(B)]
    if name == "iq_learn" and trajs is not None:
        from reward_privacy.observers import iq_learn

        return [(np.asarray(r.reward), _diag_info(r.diagnostics))
                for r in iq_learn.fit_batch(mdp, trajs, [seed] * B, **cfg["params"])]
    out = []
    for i in range(B):
        if trajs is None:
            res = observers.observe(name, mdp, state_occupancy=occ[i], seed=seed, **cfg["params"])
        else:
            res = observers.observe(name, mdp, trajectories=trajs[i], seed=seed, **cfg["params"])
        out.append((np.asarray(res.reward), _diag_info(res.diagnostics)))
        print(f"[observe] point {i + 1}/{B} done", file=sys.stderr)
    return out


def main(sm) -> None:
    cfg = sm.params.cfg
    seed = int(sm.wildcards.seed)
    meta = read_json(sm.input.meta)
    head = {"env": sm.wildcards.env, "algorithm": sm.wildcards.algo, "observer": cfg["key"], "seed": seed,
            "skipped": bool(meta["skipped"]), "reason": meta.get("reason", "")}
    if meta["skipped"]:
        write_json(sm.output[0], {**head, "runs": []})
        return
    t0 = time.perf_counter()
    mdp = TabularMDP.load(sm.input.mdp)
    ref = load_dataclass(sm.input.ref, planners.Reference)
    pol = load_npz(sm.input.npz)
    rewards = recover(sm, cfg, mdp, pol, seed)
    base = float(meta.get("base", ref.e_hat))
    runs = []
    for point, (rec, info) in zip(meta["points"], rewards, strict=True):
        s = metrics.score(mdp, rec)
        if cfg["grid_baseline"] == "e_minus":
            s["rollout"], s["rollout_unclipped"] = metrics.rollout(mdp, rec, e_star=float(ref.e_star), e_hat=base)
        runs.append({**{k: float(v) for k, v in s.items()}, **info,
                     **{k: (NAN if point.get(k) is None else float(point[k])) for k in POINT_KEYS}})
    write_json(sm.output[0], {**head, "runs": runs})
    print(f"[observe] {head['env']} seed {seed} {head['algorithm']} {cfg['key']}: "
          f"mean |pearson| {np.mean([r['pearson_abs'] for r in runs]):.3f} ({time.perf_counter() - t0:.1f} s)",
          file=sys.stderr)


main(snakemake)  # noqa: F821
