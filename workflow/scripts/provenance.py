"""Rule provenance: paper_tables/PROVENANCE.md and benchmarks/results/dag.json.

Commit, config hash, date, and the wall time of the run per rule group, from the jobs' benchmark files
(``results/benchmarks/<group>/...tsv``: each job's wall seconds ``s`` and ``cpu_time``). The run's total
wall time is the span from the earliest job start (a file's mtime minus its ``s``) to now: on a cold
run (empty ``results/``) that is the run's elapsed time up to this rule (:mod:`reward_privacy.run_provenance`).
"""
import sys
from pathlib import Path

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

from reward_privacy.io_utils import write_json, write_text  # noqa: E402
from reward_privacy.run_provenance import collect, host_info, provenance_markdown  # noqa: E402


OUTPUTS = ("paper_tables/", "figures/", "docs/reports/", "benchmarks/results/dag.json")  # tracked files the DAG writes


def main(sm) -> None:
    repo = Path(sm.scriptdir).resolve().parents[1] if hasattr(sm, "scriptdir") else Path.cwd()
    p = collect(repo, "results/benchmarks", outputs=OUTPUTS)
    jobs, g = p.jobs, p.groups
    cfg = sm.params.cfg
    host = host_info()
    write_text(sm.output[0], provenance_markdown("# Provenance of paper_tables/ and figures/", p,
                                                 cfg["config_hash"], cfg["cores"], cfg["config"], host))
    write_json(sm.output[1], {
        "command": "make reproduce",  # the paper profile, cold (rm -rf results first) for the wall time
        "total_wall_s": round(p.span, 1),
        "summed_job_wall_s": round(float(jobs["s"].sum()), 1),
        "summed_job_cpu_s": round(float(jobs["cpu_s"].sum()), 1),
        "n_jobs_benchmarked": int(len(jobs)),
        "cores": cfg["cores"],
        "commit": p.commit,
        "config_hash": cfg["config_hash"],
        "date_utc": p.date,
        "host": host,
        "groups": {r.group: {"jobs": int(r.jobs), "wall_s": round(float(r.wall_s), 2), "cpu_s": round(float(r.cpu_s), 2),
                             "max_job_s": round(float(r.max_job_s), 2)} for r in g.itertuples()},
    })


main(snakemake)  # noqa: F821
