"""Rule provenance: paper_tables/PROVENANCE.md (commit, config hash, date, wall time per rule group)."""
import datetime
import subprocess
import sys
from pathlib import Path

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import pandas as pd  # noqa: E402
import yaml  # noqa: E402

from reward_privacy.io_utils import write_text  # noqa: E402


def git(*args, cwd):
    try:
        return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(sm) -> None:
    repo = Path(sm.scriptdir).resolve().parents[1] if hasattr(sm, "scriptdir") else Path.cwd()
    rows = []
    for tsv in sorted(Path("results/benchmarks").rglob("*.tsv")):
        b = pd.read_csv(tsv, sep="\t")
        rows.append({"group": tsv.relative_to("results/benchmarks").parts[0], "s": float(b["s"].sum())})
    wall = pd.DataFrame(rows, columns=["group", "s"]).groupby("group")["s"].agg(["count", "sum"]).reset_index()
    lines = ["# Provenance of paper_tables/ and figures/", "",
             f"- commit: `{git('rev-parse', 'HEAD', cwd=repo)}` (dirty files: "
             f"{len([x for x in git('status', '--porcelain', cwd=repo).splitlines() if x])})",
             f"- config hash (sha256 of the validated config, sorted keys, first 16 hex): `{sm.params.cfg['config_hash']}`",
             f"- date (UTC): {datetime.datetime.now(datetime.UTC).strftime('%Y-%m-%d %H:%M')}",
             f"- total job wall time (sum over jobs, from benchmark files): {wall['sum'].sum():.0f} s", "",
             "| rule group | jobs | summed wall time (s) |", "|---|---|---|"]
    lines += [f"| {r.group} | {r.count} | {r.sum:.1f} |" for r in wall.itertuples()]
    lines += ["", "## Config", "", "```yaml", yaml.safe_dump(sm.params.cfg["config"], sort_keys=True).rstrip(), "```", ""]
    write_text(sm.output[0], "\n".join(lines))


main(snakemake)  # noqa: F821
