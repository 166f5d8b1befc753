"""Rule observe: for each (algorithm, observer) pair of one (env, seed), fit the observer to all constraint
points of the policy file and score the rewards.

The pairs of a group run one after another in this process, each on its own freshly loaded MDP, reference
and policy file: the same fits and outputs as a job of its own. The group's mce_paper fits on true
occupancies are trained together by observers.mce_paper.fit_many (one batch where a run's fit does not
depend on its batch mates, bit for bit; else one call per policy file).

mce_paper on the true occupancy uses observers.mce_paper.fit_batch (all points in one batch); the other
observers run point by point. Per-run values: pearson (signed), pearson_abs, epic, rollout (clipped),
rollout_unclipped; the fit's diagnostics fit_n_iter, fit_converged (its own stopping rule met: 1 / 0),
fit_grad_norm (the last gradient's L2 norm; mce_exact: its max-abs gradient); and the private policy's
own return, e_min, r, entropy, lambda and plan diagnostics (constraint slack, exact gap, E-).
"""
import json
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


def mce_demos(cfg, mdp, pol, seed):
    """``(demonstration occupancies (B, S), mce_paper params)`` of an observer that is an mce_paper fit on
    occupancies (mce_paper on the true ones; irl_max / irl_random with their mce_paper backend on the
    filtered ones), else None."""
    name = cfg["key"]
    if cfg["n_demos"] is not None:
        return None
    occ = pol["state_occupancy"]  # (B, S)
    if name == "mce_paper":
        return occ, dict(cfg["params"])
    if name in ("irl_max", "irl_random") and cfg["params"].get("irl", "mce_paper") == "mce_paper":
        # deception_aware.observe point by point, with the MCE-IRL fits batched over the points
        from reward_privacy.observers import deception_aware

        p = dict(cfg["params"])
        p.pop("irl", None)
        filt = {k: p.pop(k) for k in ("percentile", "renormalise") if k in p}
        strategy = name[len("irl_"):]
        demos = [deception_aware.filter_occupancy(
            mdp, deception_aware.demo_occupancy(mdp, occ[i], None, terms="H+1"), strategy,
            np.random.default_rng(seed), **filt)[0] for i in range(occ.shape[0])]
        return np.stack(demos), p
    return None


def recover(cfg, mdp, pol, seed, fit=None):
    """Recovered rewards with the fit's diagnostics, one per constraint point: list of ((S,) or (S, A), dict).

    The mce_paper-backed observers (:func:`mce_demos`) and iq_learn (sampled demonstrations) are fitted
    in one batch over the points (``fit``: the mce_paper BatchFit if fitted with the group); the other
    observers point by point. Demonstrations for point i use default_rng([seed, i]).
    """
    name, n_demos = cfg["key"], cfg["n_demos"]
    occ = pol["state_occupancy"]  # (B, S)
    B = occ.shape[0]
    if fit is not None:
        return [(fit.rewards[i], _fit_info(fit, i)) for i in range(B)]
    mce = mce_demos(cfg, mdp, pol, seed)
    if mce is not None:  # not fitted with its group (fit_many)
        from reward_privacy.observers import mce_paper

        fit = mce_paper.fit_batch_info(mdp, mce[0], [seed] * B, **mce[1])
        return [(fit.rewards[i], _fit_info(fit, i)) for i in range(B)]
    trajs = None
    if n_demos is not None:
        trajs = [rollout.sample_trajectories(mdp, pol["policy"][i], int(n_demos), np.random.default_rng([seed, i]))
                 for i in range(B)]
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


def observe_one(member: dict, mdp_path: str, ref_path: str, fit=None) -> None:
    """Observe one (algorithm, observer) pair of the group (``member``: env, seed, algo, cfg, the policy's
    npz / meta inputs and the JSON output path; ``fit``: its mce_paper BatchFit if fitted with the group)."""
    cfg = member["cfg"]
    seed = int(member["seed"])
    meta = read_json(member["meta"])
    head = {"env": member["env"], "algorithm": member["algo"], "observer": cfg["key"], "seed": seed,
            "skipped": bool(meta["skipped"]), "reason": meta.get("reason", "")}
    if meta["skipped"]:
        write_json(member["out"], {**head, "runs": []})
        return
    t0 = time.perf_counter()
    mdp = TabularMDP.load(mdp_path)
    ref = load_dataclass(ref_path, planners.Reference)
    pol = load_npz(member["npz"])
    rewards = recover(cfg, mdp, pol, seed, fit)
    base = float(meta.get("base", ref.e_hat))
    runs = []
    for point, (rec, info) in zip(meta["points"], rewards, strict=True):
        s = metrics.score(mdp, rec)
        if cfg["grid_baseline"] == "e_minus":
            s["rollout"], s["rollout_unclipped"] = metrics.rollout(mdp, rec, e_star=float(ref.e_star), e_hat=base)
        runs.append({**{k: float(v) for k, v in s.items()}, **info,
                     **{k: (NAN if point.get(k) is None else float(point[k])) for k in POINT_KEYS}})
    write_json(member["out"], {**head, "runs": runs})
    print(f"[observe] {head['env']} seed {seed} {head['algorithm']} {cfg['key']}: "
          f"mean |pearson| {np.mean([r['pearson_abs'] for r in runs]):.3f} ({time.perf_counter() - t0:.1f} s)",
          file=sys.stderr)


def group_fits(members: list, mdp_path: str) -> dict:
    """member index -> its mce_paper BatchFit: the group's mce_paper-backed fits (:func:`mce_demos`;
    policy files not skipped), trained together per distinct parameter set by mce_paper.fit_many."""
    mdp = TabularMDP.load(mdp_path)
    todo = {}
    for i, m in enumerate(members):
        if read_json(m["meta"])["skipped"]:
            continue
        mce = mce_demos(m["cfg"], mdp, load_npz(m["npz"]), int(m["seed"]))
        if mce is not None:
            todo.setdefault(json.dumps(mce[1], sort_keys=True), []).append((i, mce))
    if not todo:
        return {}
    from reward_privacy.observers import mce_paper

    out = {}
    for batch in todo.values():
        params = batch[0][1][1]  # the same in every member of the batch
        occs = [mce[0] for _, mce in batch]
        seeds = [[int(members[i]["seed"])] * o.shape[0] for (i, _), o in zip(batch, occs)]
        out.update(zip([i for i, _ in batch], mce_paper.fit_many(mdp, occs, seeds, **params)))
        how = "in one batch" if mce_paper.batch_independent(mdp, **params) else "one file at a time"
        first, _ = mce_paper.distinct_batches(occs, seeds)
        print(f"[observe] mce_paper: {len(batch)} fits of the group, {sum(o.shape[0] for o in occs)} runs, "
              f"{len(first)} distinct ({sum(occs[j].shape[0] for j in first)} runs) fitted {how}", file=sys.stderr)
    return out


def main(sm) -> None:
    members = sm.params.members
    fits = group_fits(members, sm.input.mdp)
    for i, member in enumerate(members):
        observe_one(member, sm.input.mdp, sm.input.ref, fits.get(i))


main(snakemake)  # noqa: F821
