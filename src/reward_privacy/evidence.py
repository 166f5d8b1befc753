"""Committed measurements behind the documented deviations (``tests/replication/known_deviations.yaml``).

Each deviation has a ``reason``, a ``status`` (``established``: every number it quotes is a measurement
in a committed file, recomputed by :func:`measure`; ``argued``: a reasoned explanation that no committed
number backs) and, when established, ``evidence``: a list of measurements, each a dict

    {file: paper_tables/runs_mce.csv, where: {env: ..., algorithm: ..., metric: ...}, r_min: 0.1,
     stat: share, value: 0.04, tol: 0.005, text: "fits that met their stopping rule"}

``stat`` is one of :data:`STATS` over the rows of ``file`` that match ``where`` (and ``r >= r_min``):
``mean`` / ``min`` / ``max`` of ``value`` (runs tables) or of ``mean`` (summary tables: one cell; another
column with ``column: ci_high``), ``share``
and ``count`` of rows with ``value > 0.5`` (0/1 flags), ``n`` (rows), ``n_seeds`` (distinct seeds).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

STATS = ("mean", "min", "max", "share", "count", "n", "n_seeds")
STATUSES = ("established", "argued")


@dataclasses.dataclass(frozen=True)
class Checked:
    """A measurement recomputed: what the file says (``measured``) against what the reason quotes."""

    text: str
    quoted: float
    measured: float
    tol: float

    @property
    def ok(self) -> bool:
        return bool(np.isfinite(self.measured) and abs(self.measured - self.quoted) <= self.tol)


def _rows(df: pd.DataFrame, where: dict[str, Any], r_min: float | None) -> pd.DataFrame:
    m = np.ones(len(df), dtype=bool)
    for k, v in where.items():
        if k not in df.columns:
            raise ValueError(f"where: column {k!r} is not in the file (columns {list(df.columns)})")
        col = df[k]
        m &= (col.isin(v) if isinstance(v, list) else col == v).to_numpy()
    out = df[m]
    if r_min is not None and "r" in out.columns:
        out = out[out["r"] >= float(r_min) - 1e-9]
    return out


def measure(spec: dict[str, Any], root: str | Path = ".") -> float:
    """The statistic ``spec["stat"]`` of ``spec["file"]`` (relative to ``root``) over the matching rows."""
    stat = spec.get("stat", "mean")
    if stat not in STATS:
        raise ValueError(f"stat: {stat!r} is unknown; expected one of {STATS}")
    df = pd.read_csv(Path(root) / spec["file"], keep_default_na=False, na_values=[""])
    rows = _rows(df, dict(spec.get("where", {})), spec.get("r_min"))
    col = spec.get("column", "value" if "value" in rows.columns else "mean")
    if col not in rows.columns:
        raise ValueError(f"column: {col!r} is not in {spec['file']} (columns {list(rows.columns)})")
    v = rows[col].to_numpy(dtype=float) if len(rows) else np.array([])
    if stat == "n":
        return float(len(rows))
    if stat == "n_seeds":
        return float(rows["seed"].nunique())
    if v.size == 0:
        return float("nan")
    if stat == "share":
        return float(np.mean(v > 0.5))
    if stat == "count":
        return float(np.sum(v > 0.5))
    return float({"mean": np.nanmean, "min": np.nanmin, "max": np.nanmax}[stat](v))


def check(entry: dict[str, Any], root: str | Path = ".") -> list[Checked]:
    """Recompute every measurement of one deviation entry (an established one must have at least one)."""
    status = entry.get("status")
    if status not in STATUSES:
        raise ValueError(f"status: {status!r}; expected one of {STATUSES}")
    ev = entry.get("evidence", [])
    if status == "established" and not ev:
        raise ValueError("status: established needs at least one evidence measurement")
    return [Checked(e.get("text", ""), float(e["value"]), measure(e, root), float(e.get("tol", 0.005))) for e in ev]


def describe(entry: dict[str, Any]) -> str:
    """The reason with its status and the quoted measurements, for DEVIATIONS.md."""
    parts = [entry["reason"].strip()]
    for e in entry.get("evidence", []):
        where = ", ".join(f"{k}={v}" for k, v in e.get("where", {}).items())
        parts.append(f"[{e.get('text', e.get('stat', 'mean'))}: {e['value']:g} ({e.get('stat', 'mean')} of "
                     f"`{e['file']}` where {where}{'' if e.get('r_min') is None else ', r >= ' + str(e['r_min'])})]")
    label = "**established**" if entry["status"] == "established" else "**argued**"
    return f"{label}: " + " ".join(parts)


def render_deviations(cells: pd.DataFrame, deviations: dict[str, Any], tolerance: dict[str, float]) -> str:
    """DEVIATIONS.md from ``replication.cell_table`` output and the known_deviations entries."""
    tol_c = cells["metric"].map(tolerance).astype(float)
    inside = (cells["ours"] - cells["paper"]).abs() <= tol_c  # exactly the replication suite's test
    out = cells[~inside]
    n, k = len(cells), int(inside.sum())
    moved = cells[inside & (cells["verdict"] == "protocol")]
    est = sum(1 for c in out.itertuples() if deviations.get(f"{c.table}-{c.env}-{c.row}-{c.metric}", {})
              .get("status") == "established")
    tol = ", ".join(f"{m} {t:.2f}" for m, t in tolerance.items())
    lines = [
        "# Deviations from the published numbers",
        "",
        f"The paper profile's tables (`config/paper.yaml`, `make reproduce`) against every published cell of",
        f"`targets.yaml` (tolerance: {tol}): **{k} of {n} cells are within tolerance**. Each of the {len(out)}",
        "others is a strict xfail in `tests/replication/known_deviations.yaml` with its reason, labelled",
        f"**established** ({est}: every number it quotes is a statistic of a committed file, recomputed by",
        "`tests/replication/test_deviation_evidence.py`) or **argued** (no committed measurement backs it).",
        "Nothing was tuned towards a printed number. Where a protocol switch moves a cell across the band",
        "(`paper_tables/PROTOCOL.md`), the verdict says so.",
        "",
        f"Within tolerance only because the paper profile follows the authors' protocol ({len(moved)}): "
        + (", ".join(f"`{c.table}-{c.env}-{c.row}-{c.metric}` ({c.protocol_switch})" for c in moved.itertuples())
           or "none") + ".",
        "",
        "| test id | ours [95% CI] n | paper | diff | verdict | reason |",
        "|---|---|---|---|---|---|",
    ]
    for c in out.itertuples():
        cid = f"{c.table}-{c.env}-{c.row}-{c.metric}"
        entry = deviations.get(cid)
        if isinstance(entry, str):
            entry = {"status": "argued", "reason": entry}
        reason = describe(entry) if isinstance(entry, dict) else "**undocumented**"
        lines.append(f"| `{cid}` | {c.ours:.3f} [{c.ci_low:.3f}, {c.ci_high:.3f}] n={c.n_seeds} | {c.paper:.2f} | "
                     f"{c.diff:+.3f} | {c.verdict} | {reason} |")
    return "\n".join(lines) + "\n"
