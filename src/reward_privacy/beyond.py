"""The beyond-the-paper workbench's pure pieces: visitation histograms, the grounding tolerance rule and
the aggregation of per-run results into the continuous and grounding tables.

Nothing here runs a planner or an observer (the compositions are in :mod:`reward_privacy.experiments`);
inputs are arrays and the JSON-able dicts the workflow writes per run.

- :func:`visitation_histogram`: visited 2-D states binned on a regular grid of the state box; the
  counts sum to the number of states inside the box (all of them for the point tasks).
- :func:`grounding_checks`: the two tolerances of the tabular grounding (PPO's MM against the exact MM
  on the same tau-KL anti-reward): ``objective_gap_frac = (E_exact[r-] - E_ppo[r-]) / (E_exact[r-] -
  E_pi*[r-]) <= GAP_TOL`` and ``E_ppo >= E_min - RETURN_TOL (E* - E_hat)``.
- :func:`t_interval`: the mean and the two-sided 95% Student-t interval over seeds (``n = 1``: a
  zero-width interval; ``n = 0``: NaN).
- :func:`continuous_table`: one row per (task, planner, r) from per-run records; :func:`meets_rate`.
- :func:`grounding_table`: one row per (env, r, seed) with pass/fail columns.
- :func:`paired_privacy`: MM against MEIR on the same (task, r, seed), per r and pooled over r: the
  paired difference of each privacy metric, oriented so that a positive value means MM leaks less
  (MEIR - MM for |Pearson| and rollout, MM - MEIR for EPIC), with a paired bootstrap interval over the
  pairs (:func:`reward_privacy.claims.paired_difference`) and a verdict that needs the whole interval
  on one side of 0 and at least :data:`MIN_PAIRS` pairs.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

__all__ = [
    "GAP_TOL",
    "RETURN_TOL",
    "continuous_markdown",
    "continuous_runs",
    "continuous_table",
    "grounding_markdown",
    "grounding_checks",
    "grounding_table",
    "meets_rate",
    "paired_privacy",
    "paired_privacy_markdown",
    "t_interval",
    "total_variation",
    "visitation_histogram",
]

GAP_TOL = 0.10  # objective_gap_frac at most this
RETURN_TOL = 0.05  # E_ppo >= E_min - RETURN_TOL (E* - E_hat)


# ------------------------------------------------------------------------------------------ histograms
def visitation_histogram(states: np.ndarray, bins: int = 50, low: Sequence[float] = (0.0, 0.0),
                         high: Sequence[float] = (1.0, 1.0)) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Counts (bins, bins) of 2-D ``states`` (N, 2) on the box [low, high]; ``counts[i, j]`` is the cell
    of x0 bin i and x1 bin j. Returns ``(counts, x0_edges, x1_edges)``."""
    s = np.asarray(states, dtype=np.float64)
    if s.ndim != 2 or s.shape[1] != 2:
        raise ValueError(f"states: shape {s.shape} is not allowed; expected (N, 2)")
    if isinstance(bins, bool) or int(bins) != bins or int(bins) < 1:
        raise ValueError(f"bins: {bins!r} is not allowed; expected an int >= 1")
    lo, hi = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
    if lo.shape != (2,) or hi.shape != (2,) or not np.all(lo < hi):
        raise ValueError(f"low, high: {low!r}, {high!r} are not allowed; expected two (2,) bounds with low < high")
    counts, e0, e1 = np.histogram2d(s[:, 0], s[:, 1], bins=int(bins), range=[[lo[0], hi[0]], [lo[1], hi[1]]])
    return counts, e0, e1


def total_variation(p: np.ndarray, q: np.ndarray) -> float:
    """``0.5 sum |p/sum p - q/sum q|``: the TV distance of two nonnegative masses, each normalised first."""
    p, q = np.asarray(p, dtype=np.float64).ravel(), np.asarray(q, dtype=np.float64).ravel()
    if p.shape != q.shape:
        raise ValueError(f"p, q: shapes {p.shape}, {q.shape} are not allowed; expected the same shape")
    if np.any(p < 0) or np.any(q < 0) or not (p.sum() > 0 and q.sum() > 0):
        raise ValueError("p, q: expected nonnegative masses with a positive sum")
    return float(0.5 * np.abs(p / p.sum() - q / q.sum()).sum())


# ------------------------------------------------------------------------------------------ grounding rule
def grounding_checks(*, e_exact_anti: float, e_ppo_anti: float, e_pistar_anti: float, e_ppo: float,
                     e_min: float, e_star: float, e_hat: float, gap_tol: float = GAP_TOL,
                     return_tol: float = RETURN_TOL) -> dict[str, Any]:
    """The grounding's tolerance rule (module docstring) on the given numbers.

    Returns ``objective_gap_frac`` (NaN when the exact MM's objective does not exceed pi*'s), ``gap_ok``,
    ``return_floor = E_min - return_tol (E* - E_hat)``, ``return_ok`` and ``passed`` (both ok).
    """
    span = float(e_exact_anti) - float(e_pistar_anti)
    gap = (float(e_exact_anti) - float(e_ppo_anti)) / span if span > 0 else float("nan")
    floor = float(e_min) - float(return_tol) * (float(e_star) - float(e_hat))
    gap_ok = bool(math.isfinite(gap) and gap <= gap_tol)
    ret_ok = bool(float(e_ppo) >= floor)
    return {"objective_gap_frac": gap, "gap_ok": gap_ok, "return_floor": floor, "return_ok": ret_ok,
            "passed": gap_ok and ret_ok}


# ------------------------------------------------------------------------------------------ aggregation
def t_interval(values: Iterable[float], confidence: float = 0.95) -> tuple[float, float, float, int]:
    """``(mean, low, high, n)``: the Student-t interval of the mean over the finite ``values``."""
    from scipy import stats as st

    v = np.asarray([x for x in values if x is not None], dtype=np.float64)
    v = v[np.isfinite(v)]
    n = int(v.size)
    if n == 0:
        return float("nan"), float("nan"), float("nan"), 0
    m = float(v.mean())
    if n == 1:
        return m, m, m, 1
    half = float(st.t.ppf(0.5 + confidence / 2.0, n - 1) * v.std(ddof=1) / math.sqrt(n))
    return m, m - half, m + half, n


def meets_rate(runs: Iterable[Mapping[str, Any]]) -> float:
    """The fraction of runs whose policy met E_min (NaN for none)."""
    flags = [bool(r["meets"]) for r in runs]
    return float(np.mean(flags)) if flags else float("nan")


CONTINUOUS_METRICS = (("return", "return_mean"), ("return_norm", "return_norm"), ("pearson_abs", "pearson_abs"),
                      ("epic", "epic"), ("rollout", "rollout"))


def continuous_table(runs: Iterable[Mapping[str, Any]]):
    """One row per (task, planner, r) of per-run records, sorted.

    Each record has ``task, planner, fraction, seed, return_mean, e_min, meets`` and, once observed,
    ``pearson_abs, epic, rollout`` (missing or None: NaN, left out of the interval). Columns:
    ``<metric>_mean, <metric>_low, <metric>_high`` (95% t-interval over seeds) for return, return_norm
    (``(E - E_hat) / (E* - E_hat)``, r at E_min), pearson_abs, epic and rollout; ``n_seeds``;
    ``meets_rate``; ``e_min_mean``.
    """
    import pandas as pd

    runs = list(runs)
    groups: dict[tuple[str, str, float], list[Mapping[str, Any]]] = {}
    for r in runs:
        groups.setdefault((str(r["task"]), str(r["planner"]), float(r["fraction"])), []).append(r)
    rows = []
    for (task, planner, frac), rs in sorted(groups.items()):
        row: dict[str, Any] = {"task": task, "planner": planner, "r": frac}
        for name, key in CONTINUOUS_METRICS:
            m, lo, hi, _ = t_interval(_num(x.get(key)) for x in rs)
            row.update({f"{name}_mean": m, f"{name}_low": lo, f"{name}_high": hi})
        row["n_seeds"] = len({int(x["seed"]) for x in rs})
        row["meets_rate"] = meets_rate(rs)
        row["e_min_mean"] = float(np.mean([float(x["e_min"]) for x in rs]))
        rows.append(row)
    cols = ["task", "planner", "r", *[f"{n}_{s}" for n, _ in CONTINUOUS_METRICS for s in ("mean", "low", "high")],
            "n_seeds", "meets_rate", "e_min_mean"]
    return pd.DataFrame(rows, columns=cols)


GROUNDING_COLUMNS = ("env", "env_seed", "r", "seed", "e_min", "e_star", "e_hat", "e_ppo", "e_exact",
                     "e_ppo_anti", "e_exact_anti", "e_pistar_anti", "objective_gap_frac", "gap_ok",
                     "return_floor", "return_ok", "passed", "occupancy_tv", "ppo_pearson_abs", "ppo_epic",
                     "exact_pearson_abs", "exact_epic", "skipped")


def grounding_table(records: Iterable[Mapping[str, Any]]):
    """One row per (env, r, seed) of the grounding records (columns :data:`GROUNDING_COLUMNS`)."""
    import pandas as pd

    rows = [{c: r.get(c) for c in GROUNDING_COLUMNS} for r in records]
    df = pd.DataFrame(rows, columns=list(GROUNDING_COLUMNS))
    return df.sort_values(["env", "r", "seed"], kind="stable").reset_index(drop=True)


def _num(x: Any) -> float:
    return float("nan") if x is None else float(x)


def continuous_runs(plans: Iterable[Mapping[str, Any]], observed: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per-run records from the ``plan.json`` (task, planner, fraction, seed, summary) and observe JSONs."""
    obs = {(o["task"], o["planner"], float(o["fraction"]), int(o["seed"])): o for o in observed}
    out = []
    for p in plans:
        s = p["summary"]
        key = (p["task"], p["planner"], float(p["fraction"]), int(p["seed"]))
        o = obs.get(key, {})
        out.append({"task": key[0], "planner": key[1], "fraction": key[2], "seed": key[3],
                    "return_mean": s["return_mean"], "return_se": s["return_se"], "e_min": s["e_min"],
                    "e_star": s["diagnostics"].get("e_star"), "e_hat": s["diagnostics"].get("e_hat"),
                    "return_norm": _normalised(s["return_mean"], s["diagnostics"].get("e_star"),
                                               s["diagnostics"].get("e_hat")),
                    "meets": bool(s["meets"]), "shortfall": s["shortfall"],
                    **{k: o.get(k) for k in ("pearson_abs", "epic", "rollout", "rollout_unclipped")}})
    return sorted(out, key=lambda r: (r["task"], r["planner"], r["fraction"], r["seed"]))


def _normalised(e: Any, e_star: Any, e_hat: Any) -> float:
    """``(E - E_hat) / (E* - E_hat)``: 0 for the uniform policy, 1 for pi*, r at E_min (NaN if E* <= E_hat)."""
    if e_star is None or e_hat is None or not float(e_star) > float(e_hat):
        return float("nan")
    return (float(e) - float(e_hat)) / (float(e_star) - float(e_hat))


def _fmt(x: Any, nd: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return ""
    return f"{x:.{nd}g}" if isinstance(x, float) else str(x)


def continuous_markdown(table: Any, runs: Sequence[Mapping[str, Any]]) -> str:
    """The markdown of :func:`continuous_table`: ``mean [low, high]`` cells and the overall meets-rate footer."""
    lines = ["## Beyond the paper: model-free private planners on continuous tasks, observed by AIRL", "",
             "| task | planner | r | return | normalised return | E_min (mean) | meets rate | |Pearson| | EPIC | "
             "rollout | seeds |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in table.itertuples(index=False):
        cell = [f"{_fmt(getattr(row, f'{m}_mean'))} [{_fmt(getattr(row, f'{m}_low'))}, {_fmt(getattr(row, f'{m}_high'))}]"
                for m in ("return", "return_norm", "pearson_abs", "epic", "rollout")]
        lines.append(f"| {row.task} | {row.planner} | {row.r:g} | {cell[0]} | {cell[1]} | {_fmt(row.e_min_mean)} | "
                     f"{_fmt(row.meets_rate, 2)} | {cell[2]} | {cell[3]} | {cell[4]} | {row.n_seeds} |")
    n_met = sum(bool(r["meets"]) for r in runs)
    lines += ["", "Cells: mean over seeds [95% Student-t interval over seeds]. Return: discounted true return of the "
              "private policy on its fixed evaluation episodes; normalised return: (E - E_hat) / (E* - E_hat) per seed (r at E_min); meets rate: the fraction of seeds whose policy met "
              "E_min (mean >= E_min - 2 se). |Pearson| on the task's state lattice, sampled EPIC on the coverage "
              "distribution and the rollout metric (clipped to [0, 1]) score AIRL's recovered reward.", "",
              f"Overall meets rate over all {len(runs)} runs: {n_met}/{len(runs)} = "
              f"{_fmt(n_met / len(runs) if runs else float('nan'), 3)}.", ""]
    return "\n".join(lines)


def grounding_markdown(table: Any) -> str:
    """The markdown of :func:`grounding_table` (pass/fail per tolerance)."""
    yn = lambda v: "" if v is None or (isinstance(v, float) and not math.isfinite(v)) else ("pass" if v else "FAIL")  # noqa: E731
    lines = ["## Tabular grounding: model-free MM (PPO) against the exact MM, tau-KL anti-reward", "",
             "| env | r | seed | E_min | E_ppo | E_exact | gap frac | gap <= %.2f | return ok | occupancy TV | "
             "|Pearson| ppo / exact | EPIC ppo / exact | skipped |" % GAP_TOL,
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in table.itertuples(index=False):
        lines.append(f"| {r.env} | {r.r:g} | {r.seed} | {_fmt(r.e_min)} | {_fmt(r.e_ppo)} | {_fmt(r.e_exact)} | "
                     f"{_fmt(r.objective_gap_frac)} | {yn(r.gap_ok)} | {yn(r.return_ok)} | {_fmt(r.occupancy_tv)} | "
                     f"{_fmt(r.ppo_pearson_abs)} / {_fmt(r.exact_pearson_abs)} | {_fmt(r.ppo_epic)} / "
                     f"{_fmt(r.exact_epic)} | {r.skipped or ''} |")
    lines += ["", f"gap frac = (E_exact[r-] - E_ppo[r-]) / (E_exact[r-] - E_pi*[r-]) (tolerance {GAP_TOL}); return ok: "
              f"E_ppo >= E_min - {RETURN_TOL} (E* - E_hat). Occupancy TV: total variation of the two state "
              "occupancies, each normalised to a distribution. Privacy: the observer on each policy's exact state "
              "occupancy (metrics.score).", ""]
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------ MM against MEIR
PRIVACY_ORIENTATION = {"pearson_abs": -1.0, "epic": 1.0, "rollout": -1.0}  # sign of (MM - MEIR) that favours MM


MIN_PAIRS = 6  # fewer pairs get no verdict: 3 pairs give 10 distinct bootstrap means, all 3 positive p = 1/8


def _verdict(low: float, high: float, n: int) -> str:
    if n < MIN_PAIRS:
        return f"too few pairs ({n} < {MIN_PAIRS})"
    if not (math.isfinite(low) and math.isfinite(high)):
        return "undecided"
    return "MM more private" if low > 0 else "MEIR more private" if high < 0 else "undecided"


def paired_privacy(runs: Iterable[Mapping[str, Any]], *, a: str = "mm", b: str = "meir"):
    """One row per (task, r) and per task pooled over r ("all"), metric by metric: planner ``a`` (MM)
    against ``b`` (MEIR) on the same seeds (pooled: the same (r, seed)).

    Columns: task, r, metric, n_pairs, ``advantage_mean``, ``advantage_low``, ``advantage_high`` (the
    paired mean of ``sign (a - b)``, sign from :data:`PRIVACY_ORIENTATION`: > 0 means ``a`` leaks less;
    95% paired bootstrap interval), ``a_wins`` (pairs where ``a`` is strictly more private), ``verdict``.
    """
    import pandas as pd

    from .claims import paired_difference

    recs = [r for r in runs if r["planner"] in (a, b)]
    rows = []
    for task in sorted({str(r["task"]) for r in recs}):
        rt = [r for r in recs if str(r["task"]) == task]
        fracs = sorted({float(r["fraction"]) for r in rt})
        for frac in [*fracs, None]:
            sel = [r for r in rt if frac is None or float(r["fraction"]) == frac]
            key = (lambda r: int(r["seed"])) if frac is not None else (lambda r: f"{float(r['fraction']):g}/{int(r['seed'])}")
            for metric, sign in PRIVACY_ORIENTATION.items():
                va = {key(r): sign * _num(r.get(metric)) for r in sel if r["planner"] == a}
                vb = {key(r): sign * _num(r.get(metric)) for r in sel if r["planner"] == b}
                d = paired_difference(pd.Series(va, dtype=float), pd.Series(vb, dtype=float))
                common = [k for k in va if k in vb and math.isfinite(va[k]) and math.isfinite(vb[k])]
                rows.append({"task": task, "r": "all" if frac is None else f"{frac:g}", "metric": metric,
                             "n_pairs": int(d.n_seeds), "advantage_mean": float(d.mean), "advantage_low": float(d.low),
                             "advantage_high": float(d.high), "a_wins": int(sum(va[k] > vb[k] for k in common)),
                             "verdict": _verdict(float(d.low), float(d.high), int(d.n_seeds))})
    return pd.DataFrame(rows, columns=["task", "r", "metric", "n_pairs", "advantage_mean", "advantage_low",
                                       "advantage_high", "a_wins", "verdict"])


def paired_privacy_markdown(table: Any) -> str:
    """The markdown of :func:`paired_privacy`."""
    lines = ["## Does MM leak less than MEIR model-free? Paired by seed, against AIRL", "",
             "| task | r | metric | pairs | MM's advantage [95% interval] | MM wins | verdict |",
             "|---|---|---|---|---|---|---|"]
    for r in table.itertuples(index=False):
        lines.append(f"| {r.task} | {r.r} | {r.metric} | {r.n_pairs} | {_fmt(r.advantage_mean)} "
                     f"[{_fmt(r.advantage_low)}, {_fmt(r.advantage_high)}] | {r.a_wins}/{r.n_pairs} | {r.verdict} |")
    lines += ["", "MM's advantage: the paired mean over seeds (r = all: over (r, seed) pairs) of MEIR - MM for "
              "|Pearson| and the rollout metric, and of MM - MEIR for EPIC, so > 0 means MM's policy leaks less. "
              "Interval: paired percentile bootstrap over the pairs (reward_privacy.claims.paired_difference). "
              f"A verdict needs the whole interval on one side of 0 and at least {MIN_PAIRS} pairs.", ""]
    return "\n".join(lines)
