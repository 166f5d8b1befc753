"""Provenance of a workflow run: commit, dirty-file count, config hash, date, and the run's wall time and
CPU seconds per rule group from the jobs' Snakemake benchmark files.

``job_table(root)`` reads every ``<root>/<group>/...tsv`` (one per job: wall seconds ``s`` and
``cpu_time``); a job's start is its file's mtime minus its ``s``, so the run's span is from the earliest
start to now (on a cold run, the elapsed time up to the provenance rule). ``provenance_markdown`` writes
the markdown both workbenches commit (the paper's ``PROVENANCE.md`` and ``PROVENANCE_beyond.md``).
"""

from __future__ import annotations

import datetime
import subprocess
import time
from pathlib import Path
from typing import Any

__all__ = ["RunProvenance", "collect", "git", "group_table", "job_table", "provenance_markdown"]


def git(*args: str, cwd: str | Path) -> str:
    """``git <args>`` in ``cwd`` (stdout stripped), or ``"unknown"``."""
    try:
        return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def job_table(root: Path):
    """One row per benchmarked job: group, wall s, cpu s, start (epoch s)."""
    import pandas as pd

    rows = []
    for tsv in sorted(Path(root).rglob("*.tsv")):
        b = pd.read_csv(tsv, sep="\t")
        s = float(b["s"].sum())
        cpu = float(pd.to_numeric(b.get("cpu_time", pd.Series([0.0])), errors="coerce").fillna(0.0).sum())
        rows.append({"group": tsv.relative_to(root).parts[0], "s": s, "cpu_s": cpu,
                     "start": tsv.stat().st_mtime - s})
    return pd.DataFrame(rows, columns=["group", "s", "cpu_s", "start"])


def group_table(jobs):
    """Per rule group: jobs, summed wall, summed CPU, longest job; sorted by summed wall (descending)."""
    return jobs.groupby("group").agg(jobs=("s", "size"), wall_s=("s", "sum"), cpu_s=("cpu_s", "sum"),
                                     max_job_s=("s", "max")).reset_index().sort_values("wall_s", ascending=False)


class RunProvenance:
    """What :func:`collect` gathers: commit, dirty, date (UTC), span (s), jobs and groups tables."""

    def __init__(self, commit: str, dirty: int, date: str, span: float, jobs: Any, groups: Any) -> None:
        self.commit, self.dirty, self.date, self.span, self.jobs, self.groups = commit, dirty, date, span, jobs, groups


def collect(repo: str | Path, benchmarks: str | Path) -> RunProvenance:
    """Read git state of ``repo`` and the benchmark files under ``benchmarks``."""
    jobs = job_table(Path(benchmarks))
    now = time.time()
    span = float(now - jobs["start"].min()) if len(jobs) else 0.0
    commit = git("rev-parse", "HEAD", cwd=repo)
    dirty = len([x for x in git("status", "--porcelain", cwd=repo).splitlines() if x])
    date = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M")
    return RunProvenance(commit, dirty, date, span, jobs, group_table(jobs))


def provenance_markdown(title: str, p: RunProvenance, config_hash: str, cores: Any, config: Any) -> str:
    """The provenance markdown: header lines, the per-group table and the config as YAML."""
    import yaml

    jobs, g, span = p.jobs, p.groups, p.span
    lines = [title, "",
             f"- commit: `{p.commit}` (dirty files: {p.dirty})",
             f"- config hash (sha256 of the validated config, sorted keys, first 16 hex): `{config_hash}`",
             f"- date (UTC): {p.date}",
             f"- run wall time: {span:.0f} s ({span / 60:.1f} min), from the first job's start to this rule "
             f"(a cold run's elapsed time; {cores} cores requested by the caller's --cores)",
             f"- summed job wall time: {jobs['s'].sum():.0f} s; summed job CPU time: {jobs['cpu_s'].sum():.0f} s", "",
             "| rule group | jobs | summed wall (s) | summed CPU (s) | longest job (s) |", "|---|---|---|---|---|"]
    lines += [f"| {r.group} | {r.jobs} | {r.wall_s:.1f} | {r.cpu_s:.1f} | {r.max_job_s:.1f} |" for r in g.itertuples()]
    lines += ["", "## Config", "", "```yaml", yaml.safe_dump(config, sort_keys=True).rstrip(), "```", ""]
    return "\n".join(lines)
