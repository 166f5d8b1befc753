"""Rule dqfn_compare: MM (tau-KL, rho W-1 NN) and MEIR at E_min = E_dp; MCE-IRL on all of them and DQFN.

Table 1 uses the signed Pearson and EPIC of each recovered reward. Every planner is solved at E_min = E_dp
(capped at E*): below an anti-reward's own E- the constraint is slack and MM returns the anti-reward's
optimum (lambda -> 0, as the authors' bisection), recorded in "slack". Protocol switch
``dqfn_tau_kl_skip``: ``none`` (the authors' Det_KL has no seed-skip check) or ``e_hat`` (skip a seed
whose tau-KL E- exceeds E_hat, as the Table 3 runs); the W-1 NN anti-reward keeps its E- <= E_hat
check. A skipped planner has no row; the reason is recorded in "skipped", and "would_skip" records,
per anti-reward row, whether the E- > E_hat check would have dropped it (PROTOCOL.md's measurement).

One job per (env, seed) runs every noise level in turn; each anti-reward depends on the MDP and the seed
only, so it is built once and reused (the same object a job per level would build).
"""
import sys
import time

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402

from reward_privacy import anti_rewards, metrics, observers, planners  # noqa: E402
from reward_privacy.io_utils import load_dataclass, read_json, write_json  # noqa: E402
from reward_privacy.mdp import TabularMDP, load_npz, save_npz  # noqa: E402


def compare_one(sm, sigma: float, dqfn_npz: str, dqfn_meta: str, out_json: str, out_npz: str, antis: dict) -> None:
    """One noise level; ``antis`` caches each row's anti-reward across the levels of the job."""
    cfg = sm.params.cfg
    seed = int(sm.wildcards.seed)
    t0 = time.perf_counter()
    mdp = TabularMDP.load(sm.input.mdp)
    ref = load_dataclass(sm.input.ref, planners.Reference)
    dq = load_npz(dqfn_npz)
    dmeta = read_json(dqfn_meta)
    e_min = min(float(dmeta["e_dp"]), float(ref.e_star))
    rows = {"dqfn": {"occ": np.asarray(dq["state_occupancy"]), "policy_return": float(dmeta["e_dp"])}}
    slack, skipped, would_skip = {}, {}, {}
    for row, algo in cfg["compare"].items():
        kwargs = {"ref": ref, "seed": seed}
        if algo.get("anti_reward"):
            if row not in antis:
                antis[row] = anti_rewards.make(algo["anti_reward"], mdp, ref, rng=np.random.default_rng(seed),
                                               **algo.get("anti_reward_params", {}))
            anti = antis[row]
            check = "pi_star"
            if anti.name == "tau_kl" and cfg["protocol"]["dqfn_tau_kl_skip"] == "none":
                check = "none"
            kwargs.update(anti_reward=anti, method=cfg["method"], skip_check=check)
            would_skip[row] = bool(float(anti.e_minus) > float(ref.e_hat))
            if e_min < float(anti.e_minus):
                slack[row] = (f"E_dp = {e_min:.6g} is below the anti-reward's E- = {float(anti.e_minus):.6g}: "
                              "the constraint is slack (lambda -> 0)")
                print(f"[dqfn_compare] {row}: {slack[row]}", file=sys.stderr)
        target = e_min
        try:
            res = planners.plan(mdp, algo["planner"], e_min=target, **kwargs, **cfg["planning_params"])
        except planners.SeedSkipped as exc:
            skipped[row] = str(exc)
            print(f"[dqfn_compare] {row}: skipped: {exc}", file=sys.stderr)
            continue
        rows[row] = {"occ": np.asarray(res.state_occupancy), "policy_return": float(res.expected_return),
                     "e_min": target}
    names = list(rows)
    occ = np.stack([rows[n]["occ"] for n in names])
    if cfg["observer"] == "mce_paper":
        from reward_privacy.observers import mce_paper

        rec = list(mce_paper.fit_batch(mdp, occ, [seed] * len(names), **cfg["observer_params"]))
    else:
        rec = [observers.observe(cfg["observer"], mdp, state_occupancy=o, seed=seed, **cfg["observer_params"]).reward
               for o in occ]
    out = {"env": sm.wildcards.denv, "sigma": float(sigma), "seed": seed, "e_min": e_min,
           "e_star": float(ref.e_star), "e_hat": float(ref.e_hat), "clipped": {}, "slack": slack, "skipped": skipped,
           "would_skip": would_skip, "protocol": cfg["protocol"],
           "rows": {}}
    for n, r in zip(names, rec, strict=True):
        s = metrics.score(mdp, r)
        out["rows"][n] = {**{k: float(v) for k, v in s.items()}, "policy_return": rows[n]["policy_return"]}
    save_npz(out_npz, names=np.asarray(names), state_occupancy=occ)
    write_json(out_json, out)
    print(f"[dqfn_compare] {out['env']} sigma {out['sigma']} seed {seed}: "
          + ", ".join(f"{n} rho={out['rows'][n]['pearson']:.3f}" for n in names)
          + f" ({time.perf_counter() - t0:.1f} s)", file=sys.stderr)


def main(sm) -> None:
    antis: dict = {}
    files = zip(sm.params.sigmas, sm.input.dqfn, sm.input.dqfn_meta, sm.output.json, sm.output.npz, strict=True)
    for sigma, dq_npz, dq_meta, out_json, out_npz in files:
        compare_one(sm, sigma, dq_npz, dq_meta, out_json, out_npz, antis)


main(snakemake)  # noqa: F821
