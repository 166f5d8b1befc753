"""Rule provenance: paper_tables/PROVENANCE.md and benchmarks/results/dag.json.

Commit, config hash, date, and the wall time of the run per rule group, from the jobs' benchmark files
(``results/benchmarks/<group>/...tsv``: each job's wall seconds ``s`` and ``cpu_time``). The run's total
wall time is the span from the earliest job start (a file's mtime minus its ``s``) to now: on a cold
run (empty ``results/``) that is the run's elapsed time up to this rule.
"""
import datetime
import subprocess
import sys
import time
from pathlib import Path

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

import pandas as pd  # noqa: E402
import yaml  # noqa: E402

from reward_privacy.io_utils import write_json, write_text  # noqa: E402


def git(*args, cwd):
    try:
        return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def job_table(root: Path) -> pd.DataFrame:
    """One row per benchmarked job: group, wall s, cpu s, start (epoch s)."""
    rows = []
    for tsv in sorted(root.rglob("*.tsv")):
        b = pd.read_csv(tsv, sep="\t")
        s = float(b["s"].sum())
        cpu = float(pd.to_numeric(b.get("cpu_time", pd.Series([0.0])), errors="coerce").fillna(0.0).sum())
        rows.append({"group": tsv.relative_to(root).parts[0], "s": s, "cpu_s": cpu,
                     "start": tsv.stat().st_mtime - s})
    return pd.DataFrame(rows, columns=["group", "s", "cpu_s", "start"])


def main(sm) -> None:
    repo = Path(sm.scriptdir).resolve().parents[1] if hasattr(sm, "scriptdir") else Path.cwd()
    jobs = job_table(Path("results/benchmarks"))
    now = time.time()
    span = float(now - jobs["start"].min()) if len(jobs) else 0.0
    g = jobs.groupby("group").agg(jobs=("s", "size"), wall_s=("s", "sum"), cpu_s=("cpu_s", "sum"),
                                  max_job_s=("s", "max")).reset_index().sort_values("wall_s", ascending=False)
    commit = git("rev-parse", "HEAD", cwd=repo)
    dirty = len([x for x in git("status", "--porcelain", cwd=repo).splitlines() if x])
    date = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M")
    lines = ["# Provenance of paper_tables/ and figures/", "",
             f"- commit: `{commit}` (dirty files: {dirty})",
             f"- config hash (sha256 of the validated config, sorted keys, first 16 hex): `{sm.params.cfg['config_hash']}`",
             f"- date (UTC): {date}",
             f"- run wall time: {span:.0f} s ({span / 60:.1f} min), from the first job's start to this rule "
             f"(a cold run's elapsed time; {sm.params.cfg['cores']} cores requested by the caller's --cores)",
             f"- summed job wall time: {jobs['s'].sum():.0f} s; summed job CPU time: {jobs['cpu_s'].sum():.0f} s", "",
             "| rule group | jobs | summed wall (s) | summed CPU (s) | longest job (s) |", "|---|---|---|---|---|"]
    lines += [f"| {r.group} | {r.jobs} | {r.wall_s:.1f} | {r.cpu_s:.1f} | {r.max_job_s:.1f} |" for r in g.itertuples()]
    lines += ["", "## Config", "", "```yaml", yaml.safe_dump(sm.params.cfg["config"], sort_keys=True).rstrip(), "```", ""]
    write_text(sm.output[0], "\n".join(lines))
    write_json(sm.output[1], {
        "command": "make reproduce",  # the paper profile, cold (rm -rf results first) for the wall time
        "total_wall_s": round(span, 1),
        "summed_job_wall_s": round(float(jobs["s"].sum()), 1),
        "summed_job_cpu_s": round(float(jobs["cpu_s"].sum()), 1),
        "n_jobs_benchmarked": int(len(jobs)),
        "cores": sm.params.cfg["cores"],
        "commit": commit,
        "config_hash": sm.params.cfg["config_hash"],
        "date_utc": date,
        "groups": {r.group: {"jobs": int(r.jobs), "wall_s": round(float(r.wall_s), 2), "cpu_s": round(float(r.cpu_s), 2),
                             "max_job_s": round(float(r.max_job_s), 2)} for r in g.itertuples()},
    })


main(snakemake)  # noqa: F821
