"""Two paper runs' per-run values side by side (``replication.compare_runs``), such as the committed
``paper_tables/`` against a ``make reproduce`` on another host, and which claim verdicts differ.

Run: ``.venv/bin/python benchmarks/compare_hosts.py OTHER/paper_tables [--base paper_tables]``; prints a
Markdown table per runs file (env x observer x metric: runs in both, bit-equal, largest difference)
and the claims whose verdict differs. Not a benchmark (writes nothing).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from reward_privacy.replication import TABLES, claim_verdicts, compare_cells, compare_runs

RUNS = ("runs_mce.csv", "runs_anti_rewards.csv", "runs_strength.csv", "runs_dqfn.csv")


def _find(folder: Path, name: str) -> Path | None:
    """``folder/name``, or its gzipped copy ``name.gz`` (pandas reads either)."""
    for p in (folder / name, folder / f"{name}.gz"):
        if p.exists():
            return p
    return None


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other", type=Path, help="the other run's paper_tables/")
    ap.add_argument("--base", type=Path, default=Path("paper_tables"), help="the base run's paper_tables/")
    ap.add_argument("--metrics", nargs="*", default=["pearson", "epic", "entropy", "lam", "fit_n_iter"])
    args = ap.parse_args()
    for name in RUNS:
        a, b = _find(args.base, name), _find(args.other, name)
        if a is None or b is None:
            print(f"{name}: not in both runs")
            continue
        ra, rb = pd.read_csv(a), pd.read_csv(b)
        if "observer" not in ra.columns:  # runs_dqfn: one observer, keyed by method
            continue
        got = compare_runs(ra[ra.metric.isin(args.metrics)], rb[rb.metric.isin(args.metrics)])
        print(f"\n## {name}\n")
        print(got.to_markdown(index=False, floatfmt=".3g"))
    cells = []
    for t in TABLES:
        a, b = _find(args.base, f"{t}.csv"), _find(args.other, f"{t}.csv")
        if a is not None and b is not None:
            cells.append(compare_cells(pd.read_csv(a), pd.read_csv(b)).assign(table=t))
    if cells:
        c = pd.concat(cells, ignore_index=True)
        print("\n## published cells (mean over seeds)\n")
        print(c.groupby("table").agg(cells=("diff", "size"), equal=("diff", lambda d: int((d == 0).sum())),
                                     max_abs_diff=("diff", lambda d: d.abs().max()),
                                     within_base=("within_a", "sum"), within_other=("within_b", "sum"),
                                     flips=("flip", "sum")).reset_index().to_markdown(index=False, floatfmt=".3g"))
    ca, cb = args.base / "claims.json", args.other / "claims.json"
    if ca.exists() and cb.exists():
        va, vb = claim_verdicts(ca), claim_verdicts(cb)
        diff = {k: (va.get(k), vb.get(k)) for k in sorted(set(va) | set(vb)) if va.get(k) != vb.get(k)}
        print(f"\n## claims: {len(va)} verdicts (claims and their parts) in the base, {len(diff)} differ\n")
        for k, (x, y) in diff.items():
            print(f"- {k}: {x} -> {y}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
