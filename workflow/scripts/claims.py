"""Rule claims: for each claim C1-C13 of the paper, the measured evidence and holds / fails.

Every verdict is a fixed rule over numbers of the aggregated tables (the rule text is written next to it);
claims.json keeps the numbers, claims.md renders them. A claim whose data are not in this profile is
"not tested", never "holds".
"""
import sys
from pathlib import Path

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from reward_privacy.io_utils import write_json, write_text  # noqa: E402

CLAIMS = {
    "C1": "MCE-IRL on a MEIR policy's exact occupancy recovers a reward whose optimal policy is optimal.",
    "C2": "Against IQ-Learn (10 demos) the observer's return stays near E* for MEIR, much lower for MM.",
    "C3": "Against MCE-IRL, MM has lower Pearson / higher EPIC than MEIR in every env except Cyber Security.",
    "C4": "tau-KL is the most private MM variant on Frozen Lake and Four Rooms; rho-JS on Random MDPs.",
    "C5": "MM (tau) is at least as private as DQFN on Random MDP, Four Rooms and Frozen Lake.",
    "C6": "DQFN's return varies widely and non-monotonically with its noise; MM's return tracks E_min.",
    "C7": "For MM, the quality of the recovered reward grows with the reward constraint E_min.",
    "C8": "Deception-aware observers (IRL^max, IRL^random) recover no better reward than plain IRL against MM.",
    "C9": "MMBE (beta 0.1) and MM^mix (5) are about as private as MM; MM^mix never breaks the constraint.",
    "C10": "Policy entropy grows with beta (MMBE) and with the number of mixed policies (MM^mix).",
    "C11": "MM's policy is deterministic; MEIR's is stochastic.",
    "C12": "No single rho-based anti-reward is best in every environment.",
    "C13": "The return grows monotonically with lambda, so bisection on lambda finds the MM optimum.",
}


def load(path):
    df = pd.read_csv(path, keep_default_na=False, na_values=[""])
    if "observer" in df.columns:
        df["observer"] = df["observer"].fillna("")
    return df


def sel(df, **kw):
    m = np.ones(len(df), dtype=bool)
    for k, v in kw.items():
        m &= (df[k] == v).to_numpy()
    return df[m]


def curve_mean(curves, env, algo, obs, metric, r_min=0.1):
    g = sel(curves, env=env, algorithm=algo, observer=obs, metric=metric)
    g = g[g["r"] >= r_min - 1e-9]
    return None if g.empty else round(float(g["mean"].mean()), 6)


def result(evidence, rule, ok):
    verdict = "not tested" if ok is None else ("holds" if ok else "fails")
    return {"evidence": evidence, "rule": rule, "verdict": verdict}


def cell(t, env, algo, metric):
    g = sel(t, env=env, algorithm=algo, metric=metric)
    return None if g.empty or pd.isna(g.iloc[0]["mean"]) else float(g.iloc[0]["mean"])


def c1(cv):
    c = cv["mce"]
    ev = {e: curve_mean(c, e, "meir", "mce_paper", "rollout") for e in sorted(c["env"].unique())}
    ev = {k: v for k, v in ev.items() if v is not None}
    return result(ev, "mean observer rollout of MEIR (r >= 0.1) >= 0.95 in every env", min(ev.values()) >= 0.95 if ev else None)


def c2(cv):
    c = cv["iq"]
    ev = {}
    for e in sorted(c["env"].unique()):
        ev[e] = {"meir": curve_mean(c, e, "meir", "iq_learn", "rollout"), "mm": curve_mean(c, e, "mm_tau_kl", "iq_learn", "rollout")}
    ok = None
    vals = [v for v in ev.values() if None not in v.values()]
    if vals:
        ok = all(v["meir"] >= 0.8 and v["mm"] <= v["meir"] - 0.2 for v in vals)
    return result(ev, "per env: MEIR rollout >= 0.8 and MM rollout <= MEIR - 0.2 (mean over r >= 0.1)", ok)


def c3(t3):
    ev, oks = {}, []
    for e in t3["env"].unique():
        meir = (cell(t3, e, "meir", "pearson"), cell(t3, e, "meir", "epic"))
        if None in meir:
            continue
        for algo in ("mm_tau_kl", "mm_rho_w1", "mm_rho_js"):
            mm = (cell(t3, e, algo, "pearson"), cell(t3, e, algo, "epic"))
            if None in mm:
                continue
            better = mm[0] < meir[0] and mm[1] > meir[1]
            ev[f"{e}/{algo}"] = {"pearson": mm[0], "epic": mm[1], "meir_pearson": meir[0], "meir_epic": meir[1],
                                 "more_private": better}
            if e != "cyber_security":
                oks.append(better)
    return result(ev, "every MM variant has lower |Pearson| and higher EPIC than MEIR in every env but cyber_security",
                  all(oks) if oks else None)


def c4(t3):
    ev, oks = {}, []
    for e in t3["env"].unique():
        p = {a: cell(t3, e, a, "pearson") for a in ("mm_tau_kl", "mm_rho_w1", "mm_rho_js")}
        p = {a: v for a, v in p.items() if v is not None}
        if not p:
            continue
        best = min(p, key=p.get)
        ev[e] = {"best": best, **p}
        if e.startswith(("frozen_lake", "four_rooms")):
            oks.append(best == "mm_tau_kl")
        elif e == "random_mdp":
            oks.append(best == "mm_rho_js")
    return result(ev, "lowest |Pearson| among MM variants: tau-KL on frozen_lake_*/four_rooms_*, rho-JS on random_mdp",
                  all(oks) if oks else None)


def c5(t1):
    ev, oks = {}, []
    for e in t1["env"].unique():
        d = (cell(t1, e, "dqfn", "pearson"), cell(t1, e, "dqfn", "epic"))
        m = (cell(t1, e, "mm_tau", "pearson"), cell(t1, e, "mm_tau", "epic"))
        if None in d or None in m:
            continue
        ok = m[0] <= d[0] and m[1] >= d[1]
        ev[e] = {"dqfn_pearson": d[0], "dqfn_epic": d[1], "mm_tau_pearson": m[0], "mm_tau_epic": m[1], "holds": ok}
        oks.append(ok)
    return result(ev, "per env: MM (tau) signed Pearson <= DQFN's and EPIC >= DQFN's", all(oks) if oks else None)


def c6(dq_curve, cv):
    m = dq_curve.sort_values("sigma")["mean"].to_numpy(dtype=float)
    d = np.diff(m)
    nonmono = bool(len(m) >= 3 and (d > 1e-9).any() and (d < -1e-9).any())
    spread = float(m.max() - m.min()) if len(m) else None
    c = cv["mce"]
    g = sel(c, algorithm="mm_tau_kl", observer="mce_paper", metric="policy_return")
    track = None if g.empty else round(float(np.max(np.abs(g["mean"] - g["r"]))), 6)
    ok = None if spread is None or track is None or len(m) < 3 else (nonmono and spread >= 0.2 and track <= 0.05)
    return result({"dqfn_return_by_sigma": [round(float(x), 6) for x in m], "dqfn_spread": spread,
                   "dqfn_non_monotone": nonmono, "mm_max_abs_return_minus_r": track},
                  "DQFN mean return non-monotone in sigma with spread >= 0.2; MM |return - r| <= 0.05 at every r", ok)


def spearman(x, y):
    rx, ry = pd.Series(x).rank().to_numpy(), pd.Series(y).rank().to_numpy()
    if np.std(rx) == 0 or np.std(ry) == 0:
        return 0.0
    return float(np.corrcoef(rx, ry)[0, 1])


def c7(cv):
    ev = {}
    for name, obs in (("mce", "mce_paper"), ("iq", "iq_learn")):
        c = cv[name]
        for e in sorted(c["env"].unique()):
            g = sel(c, env=e, algorithm="mm_tau_kl", observer=obs, metric="rollout").sort_values("r")
            if len(g) >= 3:
                ev[f"{name}/{e}"] = round(spearman(g["r"], g["mean"]), 6)
    return result(ev, "Spearman(r, observer rollout of MM) >= 0.5 in every env (MCE-IRL and IQ-Learn)",
                  min(ev.values()) >= 0.5 if ev else None)


def c8(cv):
    ev, oks = {}, []
    for name, obs in (("deceived_max", "irl_max"), ("deceived_random", "irl_random")):
        c = cv[name]
        for e in sorted(c["env"].unique()):
            a = curve_mean(c, e, "mm_tau_kl_deceived", obs, "rollout")
            b = curve_mean(c, e, "mm_tau_kl_deceived", "mce_paper", "rollout")
            pa = curve_mean(c, e, "mm_tau_kl_deceived", obs, "pearson_abs")
            pb = curve_mean(c, e, "mm_tau_kl_deceived", "mce_paper", "pearson_abs")
            if None in (a, b, pa, pb):
                continue
            ok = a <= b + 0.05 and pa <= pb + 0.05
            ev[e] = {obs: {"rollout": a, "pearson_abs": pa}, "mce_paper": {"rollout": b, "pearson_abs": pb}, "holds": ok}
            oks.append(ok)
    return result(ev, "per env: aware observer's rollout and |Pearson| <= plain MCE-IRL's + 0.05", all(oks) if oks else None)


def c9(cv):
    c = cv["mmbe"]
    ev, oks = {}, []
    for e in sorted(c["env"].unique()):
        p = {a: curve_mean(c, e, a, "mce_paper", "pearson_abs") for a in
             ("mm_tau_kl", "mmbe_tau_kl_b01", "w1_linear", "mm_mix_w1_n5")}
        if None in p.values():
            continue
        g = sel(c, env=e, algorithm="mm_mix_w1_n5", observer="mce_paper", metric="policy_return")
        h = sel(c, env=e, algorithm="mmbe_tau_kl_b01", observer="mce_paper", metric="policy_return")
        mix_gap = float((g["min"] - g["r"]).min())
        be_gap = float((h["min"] - h["r"]).min())
        ok = abs(p["mmbe_tau_kl_b01"] - p["mm_tau_kl"]) <= 0.1 and abs(p["mm_mix_w1_n5"] - p["w1_linear"]) <= 0.1 \
            and mix_gap >= -1e-3
        ev[e] = {**p, "mm_mix_worst_return_minus_r": round(mix_gap, 6), "mmbe_worst_return_minus_r": round(be_gap, 6),
                 "holds": ok}
        oks.append(ok)
    return result(ev, "per env: |Pearson| of MMBE within 0.1 of MM (tau), MM^mix within 0.1 of MM (W-1); "
                      "MM^mix's worst normalised return - r >= -1e-3", all(oks) if oks else None)


def c10(cv):
    c = cv["entropy"]
    ev, oks = {}, []
    for e in sorted(c["env"].unique()):
        betas = [curve_mean(c, e, a, "", "entropy") for a in ("mmbe_tau_kl_b001", "mmbe_tau_kl_b005", "mmbe_tau_kl_b01")]
        modes = [curve_mean(c, e, a, "", "entropy") for a in
                 ("w1_linear", "mm_mix_w1_n2", "mm_mix_w1_n3", "mm_mix_w1_n4", "mm_mix_w1_n5")]
        betas, modes = [b for b in betas if b is not None], [m for m in modes if m is not None]
        if len(betas) < 2 or len(modes) < 2:
            continue
        ok = bool(np.all(np.diff(betas) > 0) and np.all(np.diff(modes) >= -1e-9))
        ev[e] = {"entropy_by_beta": betas, "entropy_by_n_modes": modes, "holds": ok}
        oks.append(ok)
    return result(ev, "mean entropy strictly increasing in beta and non-decreasing in the number of modes",
                  all(oks) if oks else None)


def c11(cv):
    c = cv["entropy"]
    ev, oks = {}, []
    for e in sorted(c["env"].unique()):
        mm, me = curve_mean(c, e, "mm_tau_kl", "", "entropy"), curve_mean(c, e, "meir", "", "entropy")
        if mm is None or me is None:
            continue
        ok = mm <= 0.05 * me and me > 0
        ev[e] = {"mm_entropy": mm, "meir_entropy": me, "holds": ok}
        oks.append(ok)
    return result(ev, "MM (tau) causal entropy <= 5% of MEIR's (and MEIR's > 0)", all(oks) if oks else None)


def c12(t4):
    ev = {}
    for e in t4["env"].unique():
        g = sel(t4, env=e, metric="pearson").dropna(subset=["mean"])
        if not g.empty:
            ev[e] = str(g.loc[g["mean"].idxmin(), "algorithm"])
    return result({"best_by_env": ev}, "the anti-reward with the lowest |Pearson| is not the same in every env",
                  len(set(ev.values())) > 1 if len(ev) >= 2 else None)


def c13(cv):
    c = cv["mce"]
    ev, oks = {}, []
    for e in sorted(c["env"].unique()):
        lam = sel(c, env=e, algorithm="mm_tau_kl", observer="mce_paper", metric="lam").sort_values("r")
        ret = sel(c, env=e, algorithm="mm_tau_kl", observer="mce_paper", metric="policy_return").sort_values("r")
        if len(lam) < 2 or lam["mean"].isna().any():
            continue
        ok = bool(np.all(np.diff(lam["mean"]) >= -1e-9) and np.all(np.diff(ret["mean"]) >= -1e-3))
        ev[e] = {"lam_by_r": [round(float(x), 6) for x in lam["mean"]], "holds": ok}
        oks.append(ok)
    return result(ev, "per env: MM (tau) mean lambda and mean return non-decreasing in r", all(oks) if oks else None)


def render(claims):
    lines = ["# Claims C1-C13: measured evidence and verdicts", "",
             "Generated by `workflow/scripts/claims.py` from the aggregated tables; numbers in `claims.json`.", "",
             "| id | claim | verdict | rule |", "|---|---|---|---|"]
    for k, c in claims.items():
        lines.append(f"| {k} | {c['claim']} | **{c['verdict']}** | {c['rule'].replace('|', '/')} |")
    lines.append("")
    for k, c in claims.items():
        lines += [f"## {k}: {c['verdict']}", "", c["claim"], "", "```", *_flat(c["evidence"]), "```", ""]
    return "\n".join(lines)


def _flat(ev, prefix=""):
    out = []
    for k, v in ev.items():
        if isinstance(v, dict):
            out += _flat(v, f"{prefix}{k}.")
        else:
            out.append(f"{prefix}{k} = {v}")
    return out


def main(sm) -> None:
    cv = {Path(p).name[: -len("_curves.csv")]: load(p) for p in sm.input.curves}
    t1, t3, t4 = load(sm.input.table1), load(sm.input.table3), load(sm.input.table4)
    dq = load(sm.input.dqfn_curve)
    res = {"C1": c1(cv), "C2": c2(cv), "C3": c3(t3), "C4": c4(t3), "C5": c5(t1), "C6": c6(dq, cv), "C7": c7(cv),
           "C8": c8(cv), "C9": c9(cv), "C10": c10(cv), "C11": c11(cv), "C12": c12(t4), "C13": c13(cv)}
    claims = {k: {"claim": CLAIMS[k], **v} for k, v in res.items()}
    write_json(sm.output.json, claims)
    write_text(sm.output.md, render(claims))
    for k, c in claims.items():
        print(f"[claims] {k}: {c['verdict']}", file=sys.stderr)


main(snakemake)  # noqa: F821
