"""Replication bookkeeping from the committed tables only (no planners, no observers).

- ``cell_table``: every published cell of Tables 1, 3 and 4 (``paper_tables/table*_*.csv``, long format
  ``env, algorithm, metric, mean, ci_low, ci_high, n_seeds, paper``) as paper value against ours, with a
  verdict (``classify``).
- ``compare_runs``: two runs tables (``paper_tables/runs_*.csv``, long format ``env, algorithm, observer,
  seed, r, metric, value``), such as one host's against another's, value by value per env x observer x
  metric.
- ``observer_strength_table``: the strength experiment's summary (``results/aggregate/strength_summary.csv``)
  as one row per env x algorithm x observer.

Verdicts, in order of precedence:

- ``protocol``: a row of ``paper_tables/protocol_effects.csv`` for this cell moves it across the
  tolerance band (``|ours - paper| <= tol`` and ``|alternative - paper| <= tol`` differ);
- ``documented``: outside the tolerance and listed in ``tests/replication/known_deviations.yaml``;
- ``within``: ``|ours - paper| <= tol``;
- ``unexplained``: outside the tolerance (or no value of ours) and not documented.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Collection, Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = [
    "CELL_COLUMNS",
    "PROTOCOL_COLUMNS",
    "STRENGTH_METRICS",
    "STRENGTH_OBSERVERS",
    "TABLES",
    "TOLERANCE",
    "VERDICTS",
    "VERDICT_LABELS",
    "cell_id",
    "cell_table",
    "claim_verdicts",
    "classify",
    "compare_cells",
    "compare_runs",
    "observer_strength_markdown",
    "observer_strength_table",
    "read_deviations",
    "read_protocol_effects",
    "read_tables",
    "verdict_counts",
]

TOLERANCE: dict[str, float] = {"pearson": 0.10, "epic": 0.07}
"""|ours - paper| allowed per metric (the replication suite's, tests/replication/test_replication.py)."""

TABLES = ("table1_vs_dqfn", "table3_vs_meir", "table4_anti_rewards")
VERDICTS = ("within", "documented", "protocol", "unexplained")
VERDICT_LABELS = {
    "within": "within tolerance",
    "documented": "documented deviation",
    "protocol": "protocol effect",
    "unexplained": "unexplained miss",
}
CELL_COLUMNS = ["table", "env", "row", "metric", "paper", "ours", "ci_low", "ci_high", "n_seeds", "diff",
                "documented", "protocol_switch", "alternative", "verdict"]
PROTOCOL_COLUMNS = ["switch", "table", "env", "row", "metric", "paper_profile_value", "alternative_value",
                    "delta", "how"]


def cell_id(table: str, env: str, row: str, metric: str) -> str:
    """The replication suite's test id of a cell (the keys of known_deviations.yaml)."""
    return f"{table}-{env}-{row}-{metric}"


def _within(value: float, paper: float, tol: float) -> bool:
    return math.isfinite(value) and abs(value - paper) <= tol  # exactly the suite's test


def classify(paper: float, ours: float, tol: float, *, documented: bool = False,
             alternatives: Sequence[float] = ()) -> str:
    """The verdict of one cell (module docstring); ``alternatives``: its values under other protocols."""
    inside = _within(ours, paper, tol)
    if any(_within(float(a), paper, tol) != inside for a in alternatives if math.isfinite(float(a))):
        return "protocol"
    if inside:
        return "within"
    return "documented" if documented else "unexplained"


def read_tables(paths: Mapping[str, str | os.PathLike] | Sequence[str | os.PathLike]) -> pd.DataFrame:
    """Concatenate table CSVs with a leading ``table`` column (the file stem unless a mapping names it)."""
    items = paths.items() if isinstance(paths, Mapping) else ((Path(p).stem, p) for p in paths)
    frames = []
    for name, path in items:
        df = pd.read_csv(path)
        df.insert(0, "table", name)
        frames.append(df)
    if not frames:
        raise ValueError("read_tables: no table given")
    return pd.concat(frames, ignore_index=True)


RUN_KEYS = ["env", "algorithm", "observer", "seed", "r", "metric"]


def compare_runs(a: pd.DataFrame, b: pd.DataFrame, by: Sequence[str] = ("env", "observer", "metric")) -> pd.DataFrame:
    """Per group of ``by``: ``n`` (runs present in both, NaN in both counted equal), ``n_equal`` (the same
    float, bit for bit), ``max_abs_diff`` and ``median_abs_diff`` of ``a.value - b.value`` (NaN where one
    side is NaN and the other not: ``n_nan_mismatch``). Runs tables in long format (:data:`RUN_KEYS`)."""
    missing = [c for c in [*RUN_KEYS, "value"] if c not in a.columns or c not in b.columns]
    if missing:
        raise ValueError(f"compare_runs: columns {missing} missing; expected {[*RUN_KEYS, 'value']}")
    m = a[[*RUN_KEYS, "value"]].merge(b[[*RUN_KEYS, "value"]], on=RUN_KEYS, suffixes=("_a", "_b"))
    va, vb = m["value_a"].to_numpy(float), m["value_b"].to_numpy(float)
    both_nan = np.isnan(va) & np.isnan(vb)
    m["equal"] = (va == vb) | both_nan
    m["nan_mismatch"] = np.isnan(va) != np.isnan(vb)
    m["abs_diff"] = np.where(both_nan, 0.0, np.abs(va - vb))
    g = m.groupby(list(by), sort=True)
    return pd.DataFrame({"n": g.size(), "n_equal": g["equal"].sum(), "n_nan_mismatch": g["nan_mismatch"].sum(),
                         "max_abs_diff": g["abs_diff"].max(), "median_abs_diff": g["abs_diff"].median()}).reset_index()


def claim_verdicts(path: str | os.PathLike) -> dict[str, str]:
    """``claims.json``'s verdicts, flat: ``"C1"`` -> the claim's, ``"C1 per_env four_rooms_9x9"`` -> each
    part's (``per_env``, ``per_observer``, ``per_part``)."""
    out = {}
    for cid, c in json.loads(Path(path).read_text()).items():
        out[cid] = str(c.get("verdict"))
        for part in ("per_env", "per_observer", "per_part"):
            out.update({f"{cid} {part} {k}": str(v) for k, v in (c.get(part) or {}).items()})
    return out


def compare_cells(a: pd.DataFrame, b: pd.DataFrame) -> pd.DataFrame:
    """Two runs' table cells (``table*_*.csv``) side by side: ``diff`` of the means, whether each lies
    within the replication tolerance of the published value, and ``flip`` where exactly one does."""
    keys = [c for c in a.columns if c not in ("mean", "ci_low", "ci_high", "n_seeds", "paper")]
    m = a.merge(b, on=keys, suffixes=("_a", "_b"))
    tol = m["metric"].map(TOLERANCE)
    has = m["paper_a"].notna() & tol.notna()
    m["diff"] = m["mean_b"] - m["mean_a"]
    m["within_a"] = has & ((m["mean_a"] - m["paper_a"]).abs() <= tol)
    m["within_b"] = has & ((m["mean_b"] - m["paper_a"]).abs() <= tol)
    m["flip"] = m["within_a"] != m["within_b"]
    return m


def read_deviations(path: str | os.PathLike | None) -> dict[str, str]:
    """known_deviations.yaml as {test id: reason}; a missing path gives {}."""
    import yaml

    if path is None or not Path(path).exists():
        return {}
    return dict(yaml.safe_load(Path(path).read_text(encoding="utf-8")) or {})


def _table_name(value: str) -> str:
    """'table3_vs_meir', 'table3' or '3' -> 'table3_vs_meir' (unknown names are kept)."""
    v = str(value).strip()
    for t in TABLES:
        if v in (t, t.split("_")[0], t.split("_")[0].removeprefix("table")):
            return t
    return v


def read_protocol_effects(path: str | os.PathLike | None) -> pd.DataFrame:
    """protocol_effects.csv (columns ``PROTOCOL_COLUMNS``); a missing or empty file gives an empty table.

    ``alternative_value`` falls back to ``paper_profile_value + delta`` where it is empty.
    """
    if path is None or not Path(path).exists() or Path(path).stat().st_size == 0:
        return pd.DataFrame(columns=PROTOCOL_COLUMNS)
    df = pd.read_csv(path)
    missing = [c for c in ("switch", "table", "env", "row", "metric") if c not in df.columns]
    if missing:
        raise ValueError(f"{path}: columns {missing} are missing; expected {PROTOCOL_COLUMNS}")
    for c in ("paper_profile_value", "alternative_value", "delta"):
        df[c] = pd.to_numeric(df[c], errors="coerce") if c in df.columns else float("nan")
    alt = df["alternative_value"].fillna(df["paper_profile_value"] + df["delta"])
    df = df.assign(table=df["table"].map(_table_name), alternative_value=alt)
    return df


def cell_table(tables: pd.DataFrame, deviations: Collection[str] = (),
               effects: pd.DataFrame | None = None,
               tolerance: Mapping[str, float] = TOLERANCE) -> pd.DataFrame:
    """One row per published cell (``paper`` not empty), columns ``CELL_COLUMNS``.

    Args:
        tables: ``read_tables`` output (table, env, algorithm, metric, mean, ci_low, ci_high, n_seeds, paper).
        deviations: test ids of the documented deviations (``cell_id`` format).
        effects: ``read_protocol_effects`` output; None or empty: no protocol effects.
        tolerance: per metric.

    ``protocol_switch`` names the switches that move the cell across the band ('; '-joined, '' if none) and
    ``alternative`` the value under the first of them (NaN if none).
    """
    effects = pd.DataFrame(columns=PROTOCOL_COLUMNS) if effects is None else effects
    by_cell: dict[tuple, list[tuple[str, float]]] = {}
    for e in effects.itertuples(index=False):
        key = (e.table, e.env, e.row, e.metric)
        by_cell.setdefault(key, []).append((str(e.switch), float(e.alternative_value)))
    pub = tables.dropna(subset=["paper"])
    out = []
    for c in pub.itertuples(index=False):
        if c.metric not in tolerance:
            raise ValueError(f"cell_table: metric {c.metric!r} has no tolerance; expected one of {list(tolerance)}")
        tol = float(tolerance[c.metric])
        paper, ours = float(c.paper), float(c.mean) if pd.notna(c.mean) else float("nan")
        cid = cell_id(c.table, c.env, c.algorithm, c.metric)
        inside = _within(ours, paper, tol)
        moving = [(s, a) for s, a in by_cell.get((c.table, c.env, c.algorithm, c.metric), [])
                  if math.isfinite(a) and _within(a, paper, tol) != inside]
        verdict = classify(paper, ours, tol, documented=cid in deviations, alternatives=[a for _, a in moving])
        out.append({"table": c.table, "env": c.env, "row": c.algorithm, "metric": c.metric, "paper": paper,
                    "ours": ours, "ci_low": float(c.ci_low) if pd.notna(c.ci_low) else float("nan"),
                    "ci_high": float(c.ci_high) if pd.notna(c.ci_high) else float("nan"),
                    "n_seeds": int(c.n_seeds) if pd.notna(c.n_seeds) else 0,
                    "diff": ours - paper, "documented": cid in deviations,
                    "protocol_switch": "; ".join(dict.fromkeys(s for s, _ in moving)),
                    "alternative": moving[0][1] if moving else float("nan"), "verdict": verdict})
    return pd.DataFrame(out, columns=CELL_COLUMNS)


def verdict_counts(cells: pd.DataFrame) -> dict[str, int]:
    """{verdict: number of cells} over ``VERDICTS`` (zeros included), in that order."""
    counts = cells["verdict"].value_counts()
    return {v: int(counts.get(v, 0)) for v in VERDICTS}


# ------------------------------------------------------------------ observer strength
STRENGTH_OBSERVERS = ("mce_paper", "mce_exact", "iq_learn", "irl_max", "irl_random")
STRENGTH_METRICS = ("pearson_abs", "epic", "rollout")


def observer_strength_table(summary: pd.DataFrame, *, algorithms: Sequence[str] = ("meir", "mm_tau_kl"),
                            observers: Sequence[str] = STRENGTH_OBSERVERS,
                            metrics: Sequence[str] = STRENGTH_METRICS) -> pd.DataFrame:
    """Wide observer-strength table from an aggregate summary (env, algorithm, observer, metric, mean,
    ci_low, ci_high, n_seeds).

    One row per env x algorithm x observer present in ``summary`` (fixed order: envs sorted, then
    ``algorithms``, then ``observers``); for each metric m: ``m``, ``m_ci_low``, ``m_ci_high``; ``n_seeds``
    (the largest over the metrics); ``fit_converged`` (the share of converged fits, mean over seeds x r)
    with its interval, NaN where the observer does not report it.
    """
    s = summary.copy()
    s["observer"] = s["observer"].fillna("")
    s = s[s["algorithm"].isin(algorithms) & s["observer"].isin(observers)]
    cols = ["env", "algorithm", "observer"]
    for m in (*metrics, "fit_converged"):
        cols += [m, f"{m}_ci_low", f"{m}_ci_high"]
    cols.append("n_seeds")
    rows = []
    for env in sorted(s["env"].unique()):
        for algo in algorithms:
            for obs in observers:
                g = s[(s["env"] == env) & (s["algorithm"] == algo) & (s["observer"] == obs)]
                if g.empty:
                    continue
                row: dict[str, object] = {"env": env, "algorithm": algo, "observer": obs}
                n = 0
                for m in (*metrics, "fit_converged"):
                    sel = g[g["metric"] == m]
                    v = sel.iloc[0] if not sel.empty else None
                    for suffix, col in (("", "mean"), ("_ci_low", "ci_low"), ("_ci_high", "ci_high")):
                        row[m + suffix] = float("nan") if v is None else float(v[col])
                    if v is not None and m in metrics:
                        n = max(n, int(v["n_seeds"]))
                row["n_seeds"] = n
                rows.append(row)
    return pd.DataFrame(rows, columns=cols)


def _fmt_ci(mean: float, low: float, high: float, digits: int = 2) -> str:
    if not math.isfinite(mean):
        return "n/a"
    return f"{mean:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def observer_strength_markdown(table: pd.DataFrame, metrics: Sequence[str] = STRENGTH_METRICS) -> pd.DataFrame:
    """``observer_strength_table`` as display strings 'mean [lo, hi]' (fit_converged as a percentage)."""
    out = table[["env", "algorithm", "observer"]].copy()
    for m in metrics:
        out[m] = [_fmt_ci(a, b, c) for a, b, c in zip(table[m], table[f"{m}_ci_low"], table[f"{m}_ci_high"],
                                                        strict=True)]
    out["fit_converged"] = ["n/a" if not math.isfinite(v) else f"{100 * v:.0f}%" for v in table["fit_converged"]]
    out["n_seeds"] = table["n_seeds"].astype(int)
    return out
