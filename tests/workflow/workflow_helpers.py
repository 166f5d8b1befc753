"""Helpers to run the repository's Snakefile with the venv's snakemake."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def snakemake(*args: str, cwd: Path = REPO, timeout: int = 600) -> subprocess.CompletedProcess:
    """Run the venv's snakemake with the repository's Snakefile; capture text output."""
    cmd = [SNAKEMAKE, "--snakefile", str(REPO / "Snakefile"), *args]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)


def smoke_run(directory: Path, *targets: str) -> subprocess.CompletedProcess:
    """The smoke profile into ``directory`` (all targets, or only ``targets``)."""
    return snakemake(*targets, "--cores", "2", "--configfile", str(REPO / "config" / "smoke.yaml"),
                     "--directory", str(directory), "--quiet", "rules")


# The second (determinism) run rebuilds the tables of Tables 2-4 from scratch: MDPs, private policies,
# observers, aggregation and table rules (the DQFN / figure / report branches run once, in the first run).
DETERMINISM_TARGETS = ("paper_tables/table2_closed_forms.csv", "paper_tables/table3_vs_meir.csv",
                       "paper_tables/table4_anti_rewards.csv")


