"""Rule protocol: paper_tables/PROTOCOL.md and protocol_effects.csv (reward_privacy.protocol)."""
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import pandas as pd  # noqa: E402

from reward_privacy import protocol  # noqa: E402
from reward_privacy.io_utils import read_json, write_csv, write_text  # noqa: E402


def read(path):
    return pd.read_csv(path, keep_default_na=False, na_values=[""])


def main(sm) -> None:
    cfg = sm.params.cfg
    runs = read(sm.input.mce_runs)
    metrics = {"pearson": "pearson_abs", "epic": "epic"}
    # kl_skip_check: the seeds the pi_star check would skip, from the plan markers of the same runs
    skip = []
    for path in sm.input.plans:
        m = read_json(path)
        if m.get("skip_if_pi_star") and not m["skipped"]:
            skip.append({"env": m["env"], "algorithm": m["algorithm"], "seed": int(m["seed"])})
    skip = pd.DataFrame(skip, columns=["env", "algorithm", "seed"])
    parts = [protocol.skip_effect(runs, skip, switch="kl_skip_check", table="table3_vs_meir",
                                  rows=cfg["table3_rows"], metrics=metrics)]
    # dqfn_tau_kl_skip: the (seed) rows of Table 1's MM (tau) that the E- > E_hat check would drop
    dq = read(sm.input.dqfn_runs).rename(columns={"sigma": "r"})
    ws = dq[(dq["metric"] == "would_skip") & (dq["value"] > 0.5)]
    parts.append(protocol.skip_effect(dq, ws[["env", "algorithm", "seed"]].drop_duplicates(),
                                      switch="dqfn_tau_kl_skip", table="table1_vs_dqfn", rows={"mm_tau": "mm_tau"},
                                      metrics={"pearson": "pearson", "epic": "epic"}, min_by=None))
    # dqfn_four_rooms_doors: Table 1's Four Rooms rows against the table of the commit before the switches
    parts.append(protocol.table_delta(read(sm.input.table1), read(sm.input.table1_before),
                                      switch="dqfn_four_rooms_doors", table="table1_vs_dqfn", envs=["four_rooms"],
                                      how="against table1_vs_dqfn.csv of commit 3d6d526 (m // 2 doors; that run "
                                          "also skipped tau-KL seeds by E- > E_hat and clipped E_min to E-)"))
    # meir_r0: r = 0 is not averaged into any table; the figure point moves
    parts.append(protocol.point_delta(runs, read(sm.input.meir_r0_before), switch="meir_r0", algorithm="meir",
                                      r=0.0, metric="pearson_abs",
                                      how="against runs_mce.csv of commit 3d6d526 (MEIR searched at r = 0)"))
    parts = [p for p in parts if not p.empty]
    effects = (pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()).reindex(
        columns=protocol.EFFECT_COLUMNS)
    write_csv(sm.output.csv, effects)
    write_text(sm.output.md, protocol.render(effects, config_protocol=cfg["protocol"]))
    print(f"[protocol] {len(effects)} effect rows", file=sys.stderr)


main(snakemake)  # noqa: F821
