"""Every place this library's protocol differs from the authors' code, and the measured effect on the tables.

Two kinds of difference (``original_code.md``, cited by line):

- switches (``config: protocol``): a choice that moves a printed cell. The paper profile takes the
  authors' value; the alternative is the library's. Where the alternative only removes seeds, its value
  is computed from the same runs (:func:`skip_effect`); otherwise it is measured against the outputs of
  the commit before the switches (``workflow/resources/before_switches``, :func:`table_delta`).
- bug fixes kept in the paper profile (not switches): listed with the reason; their effect is not
  measured by the pipeline (labelled "argued") unless a committed number says otherwise.

Tables in, tables out: this module reads the long runs tables (``env, algorithm, observer, seed, r,
metric, value``; DQFN's have ``sigma`` for ``r``) and never imports planners or observers.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

SPEC = "../shared/spec/original_code.md"
EFFECT_COLUMNS = ["switch", "table", "env", "row", "metric", "paper_profile_value", "alternative_value", "delta",
                  "n_seeds_paper", "n_seeds_alt", "how"]


@dataclasses.dataclass(frozen=True)
class Difference:
    """One difference from the authors' code: ``key`` (the config switch, or a short id), what the authors
    do and what the library does, the spec line, whether it is a switch, and the paper profile's value."""

    key: str
    topic: str
    authors: str
    ours: str
    spec_lines: str
    switch: bool
    paper_profile: str


DIFFERENCES: tuple[Difference, ...] = (
    Difference("kl_skip_check", "tau-KL seed-skip check",
               "E- of -log(rho* + 1e-8) (the occupancy, not the policy) against E_hat; the same E- is the grid "
               "base E_hat := E- of the IRL^max / IRL^random runs",
               "E- of the anti-reward itself, -log(pi* + 1e-8) (`pi_star`)", "20, 293, 646-647",
               True, "rho_star (authors')"),
    Difference("dqfn_tau_kl_skip", "seed skipping in the DQFN comparison (Table 1)",
               "none for tau-KL (Det_KL has no E- check; below E- its bisection saturates at lambda -> 0)",
               "skip a seed whose tau-KL E- exceeds E_hat (`e_hat`), as in the Table 3 runs", "492-494",
               True, "none (authors')"),
    Difference("dqfn_four_rooms_doors", "Four Rooms doors of the DQFN runs (Table 1, Figures 2-3)",
               "dp_eval: n_doors = randint(1, m) under temporary_seed(seed)",
               "m // 2 doors, as discrete_eval's Four Rooms (`half`)", "155, 662-663", True, "random (authors')"),
    Difference("meir_r0", "MEIR below r = 0.1",
               "the uniform policy (on Frozen Lake it misses E_min = E_hat := 0)",
               "the bisection, which meets E_min (`search`)", "38-39, 346", True, "uniform (authors')"),
    Difference("e_min_below_e_minus", "E_min below the anti-reward's E-",
               "the bisection saturates at lambda -> 0 and returns the anti-reward's optimum (slack constraint)",
               "the same, for every user (the slack is recorded as constraint_slack)", "22, 283-284", False,
               "as the authors"),
    Difference("iq_learn", "IQ-Learn", "2 expert samples per batch, a constant-shifted reward, 16 demonstrations",
               "a correct IQ-Learn, 10 demonstrations", "27, 641-644", False, "fixed"),
    Difference("irl_max_renormalise", "IRL^max / IRL^random target",
               "the kept occupancy is not renormalised (an infeasible target); the random cluster is unseeded",
               "renormalised to the original mass; seeded choice", "28, 451", False, "fixed"),
    Difference("mm_mix_observer", "MM^mix observer", "sees the last mode's occupancy only", "sees the mixture",
               "367-368, 645", False, "fixed"),
    Difference("dqfn_noise", "DQFN noise above the buffered range", "conditions on v(s_min) (copied from PRIL)",
               "conditions on the nearest buffered state", "473, 665", False, "fixed"),
    Difference("dqfn_w1_retry", "Table 1's W-1 NN anti-reward retries",
               "regenerate up to 10 times while E- > E_dp, then assert E- < E_dp (a failing seed ends the script)",
               "regenerate up to 10 times while E- > E_hat; below E- the constraint is slack", "493-494", False,
               "ours"),
    Difference("seeding", "random streams", "unseeded torch inits, default_rng and cluster choices",
               "every draw from an explicit seed", "671-672", False, "ours"),
)


def seed_cells(runs: pd.DataFrame, *, by: str = "r", min_by: float | None = 0.1) -> pd.DataFrame:
    """Per (env, algorithm, metric, seed): the mean over the grid (``by`` >= ``min_by``), as the tables."""
    d = runs if min_by is None else runs[runs[by] >= min_by - 1e-9]
    return d.groupby(["env", "algorithm", "metric", "seed"], sort=True)["value"].mean().reset_index()


def skip_effect(runs: pd.DataFrame, skipped: pd.DataFrame, *, switch: str, table: str, rows: dict[str, str],
                metrics: dict[str, str], by: str = "r", min_by: float | None = 0.1) -> pd.DataFrame:
    """Cells of ``table`` with all seeds (the paper profile) and without the seeds the alternative skips.

    runs: long runs of the paper profile; skipped: ``env, algorithm, seed`` the alternative would drop;
    rows: table row -> algorithm key; metrics: table metric -> runs metric. Only rows with a skipped
    seed are listed.
    """
    cells = seed_cells(runs, by=by, min_by=min_by)
    drop = set(map(tuple, skipped[["env", "algorithm", "seed"]].astype({"seed": int}).to_numpy().tolist()))
    out = []
    for row, algo in rows.items():
        for tm, rm in metrics.items():
            for env, g in cells[(cells["algorithm"] == algo) & (cells["metric"] == rm)].groupby("env", sort=True):
                keep = np.array([(env, algo, int(s)) not in drop for s in g["seed"]])
                if keep.all():
                    continue
                v = g["value"].to_numpy(dtype=float)
                alt = float(v[keep].mean()) if keep.any() else float("nan")
                out.append({"switch": switch, "table": table, "env": env, "row": row, "metric": tm,
                            "paper_profile_value": float(v.mean()), "alternative_value": alt,
                            "delta": alt - float(v.mean()), "n_seeds_paper": int(v.size),
                            "n_seeds_alt": int(keep.sum()),
                            "how": "same runs; the alternative drops seeds "
                                   + ",".join(str(int(s)) for s in g["seed"][~keep])})
    return pd.DataFrame(out, columns=EFFECT_COLUMNS)


def table_delta(now: pd.DataFrame, before: pd.DataFrame, *, switch: str, table: str, envs: list[str],
                how: str) -> pd.DataFrame:
    """Cells of a table (``env, algorithm, metric, mean, n_seeds``) now against the same table before."""
    m = now.merge(before, on=["env", "algorithm", "metric"], suffixes=("", "_before"))
    m = m[m["env"].isin(envs) & m["mean"].notna()]
    out = pd.DataFrame({"switch": switch, "table": table, "env": m["env"], "row": m["algorithm"],
                        "metric": m["metric"], "paper_profile_value": m["mean"],
                        "alternative_value": m["mean_before"], "delta": m["mean_before"] - m["mean"],
                        "n_seeds_paper": m["n_seeds"], "n_seeds_alt": m["n_seeds_before"], "how": how})
    return out[EFFECT_COLUMNS].reset_index(drop=True)


def point_delta(now: pd.DataFrame, before: pd.DataFrame, *, switch: str, algorithm: str, r: float,
                metric: str, how: str) -> pd.DataFrame:
    """Mean over seeds of one metric at one grid point, now against before (a figure point, no table)."""
    out = []
    for env in sorted(set(now["env"]) & set(before["env"])):
        def pick(d: pd.DataFrame) -> np.ndarray:
            s = d[(d["env"] == env) & (d["algorithm"] == algorithm) & (d["metric"] == metric)
                  & (np.abs(d["r"] - r) < 1e-9)]
            return s["value"].to_numpy(dtype=float)

        a, b = pick(now), pick(before)
        if a.size and b.size and abs(float(b.mean() - a.mean())) > 1e-9:
            out.append({"switch": switch, "table": f"figure point r = {r:g} (not in any table)", "env": env,
                        "row": algorithm, "metric": metric, "paper_profile_value": float(a.mean()),
                        "alternative_value": float(b.mean()), "delta": float(b.mean() - a.mean()),
                        "n_seeds_paper": int(a.size), "n_seeds_alt": int(b.size), "how": how})
    return pd.DataFrame(out, columns=EFFECT_COLUMNS)


def _fmt(x: float) -> str:
    return "n/a" if not np.isfinite(x) else f"{x:+.3f}" if abs(x) < 10 else f"{x:.3g}"


def effect_summary(effects: pd.DataFrame, key: str) -> str:
    """One line: how many cells the switch moves and the largest move."""
    e = effects[effects["switch"] == key]
    if e.empty:
        return "no printed cell moves (measured: no seed or cell differs)"
    tables = e[~e["table"].str.startswith("figure")]
    if tables.empty:
        return f"no table cell moves; {len(e)} figure point(s), largest |delta| {e['delta'].abs().max():.3f}"
    gone = int(tables["delta"].isna().sum())
    lost = f"; {gone} lose every seed under the alternative" if gone else ""
    finite = tables[tables["delta"].notna()]
    if finite.empty:
        return f"{len(tables)} table cell(s) move{lost}"
    big = finite.loc[finite["delta"].abs().idxmax()]
    return (f"{len(tables)} table cell(s) move; largest |delta| {abs(big['delta']):.3f} "
            f"({big['table']} {big['env']} {big['row']} {big['metric']}){lost}")


def render(effects: pd.DataFrame, *, config_protocol: dict[str, str]) -> str:
    """PROTOCOL.md: every difference (with its spec line and switch), then the measured effects."""
    lines = [
        "# Protocol: where this library differs from the authors' code",
        "",
        "Generated by the `protocol` rule from the paper profile's runs (`reward_privacy.protocol`). The paper",
        "profile (`config/paper.yaml`) follows the authors' protocol wherever a choice moves a printed cell; each",
        "such choice is a switch under `protocol:` with the authors' value and the library's. Line numbers refer",
        f"to `{SPEC}`. Bug fixes that the paper profile keeps are listed too; their effect is argued, not",
        "measured by this pipeline.",
        "",
        "| difference | authors' code | this library | spec lines | switch | paper profile | measured effect on the tables |",
        "|---|---|---|---|---|---|---|",
    ]
    for d in DIFFERENCES:
        if d.switch:
            eff = effect_summary(effects, d.key)
        elif d.paper_profile == "as the authors":
            eff = "none: the paper profile does as the authors"
        else:
            eff = "argued (not measured by the pipeline)"
        prof = f"`{config_protocol.get(d.key, '?')}`" if d.switch else d.paper_profile
        lines.append(f"| {d.topic} (`{d.key}`) | {d.authors} | {d.ours} | {d.spec_lines} | "
                     f"{'yes' if d.switch else 'no'} | {prof} | {eff} |")
    lines += ["", "## Measured effects (`paper_tables/protocol_effects.csv`)", "",
              "`delta` = alternative - paper profile. Rows only for cells that move.", "",
              "| switch | table | env | row | metric | paper profile | alternative | delta | seeds (paper / alt) | how |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for _, e in effects.iterrows():
        lines.append(f"| `{e['switch']}` | {e['table']} | {e['env']} | {e['row']} | {e['metric']} | "
                     f"{e['paper_profile_value']:.3f} | {e['alternative_value']:.3f} | {_fmt(e['delta'])} | "
                     f"{int(e['n_seeds_paper'])} / {int(e['n_seeds_alt'])} | {e['how']} |")
    return "\n".join(lines) + "\n"
