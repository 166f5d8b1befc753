"""Rule dqfn_compare: MM (tau-KL, rho W-1 NN) and MEIR at E_min = E_dp; MCE-IRL on all of them and DQFN.

Table 1 uses the signed Pearson and EPIC of each recovered reward. A planner whose constraint E_dp is
below its feasible range (its anti-reward's E-, or E_hat for MEIR) is solved at the lowest feasible
E_min instead (a less private point for MM), and the clipping is recorded in "clipped". A seed that the
authors' skip rule drops for an anti-reward (E- > E_hat, ``planners.SeedSkipped``, as in the Table 3
runs) has no row for that planner; the reason is recorded in "skipped".
"""
import sys
import time

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402

from reward_privacy import anti_rewards, metrics, observers, planners  # noqa: E402
from reward_privacy.io_utils import load_dataclass, read_json, write_json  # noqa: E402
from reward_privacy.mdp import TabularMDP, load_npz, save_npz  # noqa: E402


def main(sm) -> None:
    cfg = sm.params.cfg
    seed = int(sm.wildcards.seed)
    t0 = time.perf_counter()
    mdp = TabularMDP.load(sm.input.mdp)
    ref = load_dataclass(sm.input.ref, planners.Reference)
    dq = load_npz(sm.input.dqfn)
    dmeta = read_json(sm.input.dqfn_meta)
    e_min = min(float(dmeta["e_dp"]), float(ref.e_star))
    rows = {"dqfn": {"occ": np.asarray(dq["state_occupancy"]), "policy_return": float(dmeta["e_dp"])}}
    infeasible, skipped = {}, {}
    for row, algo in cfg["compare"].items():
        kwargs = {"ref": ref, "seed": seed}
        low = float(ref.e_hat)
        if algo.get("anti_reward"):
            anti = anti_rewards.make(algo["anti_reward"], mdp, ref, rng=np.random.default_rng(seed),
                                     **algo.get("anti_reward_params", {}))
            kwargs.update(anti_reward=anti, method=cfg["method"])
            low = float(anti.e_minus)
        target = e_min
        if e_min < low:  # below what this planner can reach: solve at its lowest feasible return (recorded)
            target = low
            infeasible[row] = (f"E_dp = {e_min:.6g} is below the planner's lowest return {low:.6g}; "
                               f"solved at E_min = {low:.6g} instead")
            print(f"[dqfn_compare] {row}: {infeasible[row]}", file=sys.stderr)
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
    out = {"env": sm.wildcards.denv, "sigma": float(sm.wildcards.sigma), "seed": seed, "e_min": e_min,
           "e_star": float(ref.e_star), "e_hat": float(ref.e_hat), "clipped": infeasible, "skipped": skipped,
           "rows": {}}
    for n, r in zip(names, rec, strict=True):
        s = metrics.score(mdp, r)
        out["rows"][n] = {**{k: float(v) for k, v in s.items()}, "policy_return": rows[n]["policy_return"]}
    save_npz(sm.output.npz, names=np.asarray(names), state_occupancy=occ)
    write_json(sm.output.json, out)
    print(f"[dqfn_compare] {out['env']} sigma {out['sigma']} seed {seed}: "
          + ", ".join(f"{n} rho={out['rows'][n]['pearson']:.3f}" for n in names)
          + f" ({time.perf_counter() - t0:.1f} s)", file=sys.stderr)


main(snakemake)  # noqa: F821
