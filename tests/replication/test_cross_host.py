"""The committed tables against the same commit's paper run on an AVX2 host (docs/hosts/avx2): the per-run
values differ in their last bits and chaotic fits amplify that, but no published cell crosses its
tolerance band and no claim verdict changes (docs/DESIGN.md, the host notes)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from reward_privacy.replication import TABLES, claim_verdicts, compare_cells, compare_runs

ROOT = Path(__file__).resolve().parents[2]
BASE, AVX2 = ROOT / "paper_tables", ROOT / "docs" / "hosts" / "avx2"


def test_the_avx2_run_is_another_host_of_the_same_code() -> None:
    assert "torch kernels AVX2" in (AVX2 / "PROVENANCE.md").read_text()
    assert "torch kernels AVX512" in (BASE / "PROVENANCE.md").read_text()
    runs = compare_runs(pd.read_csv(BASE / "runs_mce.csv"), pd.read_csv(AVX2 / "runs_mce.csv.gz"))
    pearson = runs[runs.metric == "pearson"]
    assert pearson["n"].sum() > 1000 and pearson["n_equal"].sum() < pearson["n"].sum()  # the bits differ


def test_no_published_cell_and_no_claim_verdict_moves_with_the_host() -> None:
    for t in TABLES:
        cells = compare_cells(pd.read_csv(BASE / f"{t}.csv"), pd.read_csv(AVX2 / f"{t}.csv"))
        assert len(cells) > 0 and not cells["flip"].any(), cells.loc[cells["flip"], ["env", "algorithm", "metric"]]
        assert cells["diff"].abs().max() < 0.06, t
    base = claim_verdicts(BASE / "claims.json")
    assert len(base) > 100 and base == claim_verdicts(AVX2 / "claims.json")
