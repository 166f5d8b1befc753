"""The new figure / table / report rules resolve in the smoke profile (a dry run into a temporary directory)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
TARGETS = ("figures/figA_replication.pdf", "figures/figA_observer_strength.png", "paper_tables/observer_strength.md",
           "figures/fig3_occupancy_four_rooms.pdf", "docs/reports/replication.html",
           "docs/reports/observer_strength.html")


def dry_run(directory: Path, *targets: str) -> subprocess.CompletedProcess:
    cmd = [SNAKEMAKE, "--snakefile", str(REPO / "Snakefile"), "-n", "--cores", "1", "--configfile",
           str(REPO / "config" / "smoke.yaml"), "--directory", str(directory), *targets]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


def test_new_targets_resolve_in_the_smoke_profile(tmp_path):
    (tmp_path / "paper_tables").mkdir()
    shutil.copy(Path(__file__).with_name("fixtures") / "protocol_effects.csv", tmp_path / "paper_tables")
    res = dry_run(tmp_path, *TARGETS)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-3000:]
    for rule in ("figA_replication", "figA_observer_strength", "observer_strength_table", "fig3", "docs_report",
                 "report_replication", "report_observer_strength", "occupancy_grid", "dqfn_compare"):
        assert f"rule {rule}:" in out or f"\n{rule} " in out, f"{rule} missing from the plan"

