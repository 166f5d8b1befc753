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

__all__ = ["RunProvenance", "collect", "cpu_model", "git", "group_table", "host_info", "job_table", "provenance_markdown"]


def git(*args: str, cwd: str | Path) -> str:
    """``git <args>`` in ``cwd`` (stdout stripped), or ``"unknown"``."""
    try:
        return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``; ``platform.processor()`` elsewhere, or "unknown")."""
    import platform

    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def host_info() -> dict[str, Any]:
    """The machine a run's numbers came from: CPU model, logical CPUs, the SIMD level torch's and numpy's
    kernels dispatch to, and the BLAS numpy uses.

    The floating-point results depend on it: torch's AVX512 kernels round some operations (``sqrt``,
    reductions) unlike its AVX2 ones, and MKL and OpenBLAS pick code paths per CPU, so the committed
    tables reproduce bit for bit on a machine with the same dispatch and within their tests' tolerances
    elsewhere."""
    import os


    model = cpu_model()
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

        simd = [f for f in __cpu_dispatch__ if __cpu_features__.get(f)]
    except ImportError:  # a numpy without the private table
        simd = []
    try:
        import torch

        capability = torch.backends.cpu.get_cpu_capability()
    except ImportError:
        capability = "no torch"
    blas = "unknown"
    try:
        from threadpoolctl import threadpool_info

        blas = ", ".join(sorted({f"{i.get('internal_api')} {i.get('architecture', '')}".strip()
                                 for i in threadpool_info() if i.get("user_api") == "blas"})) or "unknown"
    except ImportError:
        pass
    return {"cpu_model": model, "logical_cpus": os.cpu_count(), "torch_cpu_capability": capability,
            "numpy_simd": simd[-1] if simd else "baseline", "blas": blas}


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
    """What :func:`collect` gathers: commit, dirty (count of changed or untracked files), dirty_other (those
    of them outside the workbench's own outputs, sorted), date (UTC), span (s), jobs and groups tables."""

    def __init__(self, commit: str, dirty: int, date: str, span: float, jobs: Any, groups: Any,
                 dirty_other: tuple[str, ...] = ()) -> None:
        self.commit, self.dirty, self.date, self.span, self.jobs, self.groups = commit, dirty, date, span, jobs, groups
        self.dirty_other = tuple(dirty_other)


def dirty_paths(status: str) -> list[str]:
    """Paths of ``git status --porcelain`` output (a rename gives its new path)."""
    # the status code (1-2 letters; a leading blank may have been stripped), then the path
    return [line.split(maxsplit=1)[1].split(" -> ")[-1].strip('"') for line in status.splitlines() if line.strip()]


def collect(repo: str | Path, benchmarks: str | Path, outputs: tuple[str, ...] = ()) -> RunProvenance:
    """Read git state of ``repo`` and the benchmark files under ``benchmarks``. ``outputs``: path prefixes
    (relative to ``repo``) that the run itself writes, such as ``"paper_tables/"``; changed files under them
    do not count in ``dirty_other``, since the provenance rule runs after the tables and figures."""
    jobs = job_table(Path(benchmarks))
    now = time.time()
    span = float(now - jobs["start"].min()) if len(jobs) else 0.0
    commit = git("rev-parse", "HEAD", cwd=repo)
    status = git("status", "--porcelain", "--untracked-files=all", cwd=repo)
    paths = [] if status == "unknown" else dirty_paths(status)
    other = sorted(x for x in paths if not x.startswith(tuple(outputs)))
    date = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M")
    return RunProvenance(commit, len(paths), date, span, jobs, group_table(jobs), tuple(other))


def _dirty_line(p: RunProvenance) -> str:
    if not p.dirty_other:
        return f"dirty files: {p.dirty}, all of them written by this run"
    shown = ", ".join(p.dirty_other[:5]) + (", ..." if len(p.dirty_other) > 5 else "")
    return f"dirty files: {p.dirty}, of which {len(p.dirty_other)} not written by this run: {shown}"


def _host_line(h: dict[str, Any]) -> str:
    return (f"{h['cpu_model']}, {h['logical_cpus']} logical CPUs; torch kernels {h['torch_cpu_capability']}, "
            f"numpy SIMD up to {h['numpy_simd']}, BLAS {h['blas']} (the bits of the results depend on these)")


def provenance_markdown(title: str, p: RunProvenance, config_hash: str, cores: Any, config: Any,
                        host: dict[str, Any] | None = None) -> str:
    """The provenance markdown: header lines (``host`` from :func:`host_info`), the per-group table and
    the config as YAML."""
    import yaml

    jobs, g, span = p.jobs, p.groups, p.span
    lines = [title, "",
             f"- commit: `{p.commit}` ({_dirty_line(p)})",
             f"- config hash (sha256 of the validated config, sorted keys, first 16 hex): `{config_hash}`",
             f"- date (UTC): {p.date}",
             f"- run wall time: {span:.0f} s ({span / 60:.1f} min), from the first job's start to this rule "
             f"(a cold run's elapsed time; {cores} cores requested by the caller's --cores)",
             f"- summed job wall time: {jobs['s'].sum():.0f} s; summed job CPU time: {jobs['cpu_s'].sum():.0f} s",
             f"- host: {_host_line(host)}" if host else "- host: not recorded", "",
             "| rule group | jobs | summed wall (s) | summed CPU (s) | longest job (s) |", "|---|---|---|---|---|"]
    lines += [f"| {r.group} | {r.jobs} | {r.wall_s:.1f} | {r.cpu_s:.1f} | {r.max_job_s:.1f} |" for r in g.itertuples()]
    lines += ["", "## Config", "", "```yaml", yaml.safe_dump(config, sort_keys=True).rstrip(), "```", ""]
    return "\n".join(lines)
