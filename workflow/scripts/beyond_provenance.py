"""Rule beyond_provenance: paper_tables/PROVENANCE_beyond.md and results/beyond/dag.json."""
import sys
from pathlib import Path

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821

from reward_privacy.io_utils import write_json, write_text  # noqa: E402
from reward_privacy.run_provenance import collect, host_info, provenance_markdown  # noqa: E402


OUTPUTS = ("paper_tables/", "figures/")  # tracked files the workbench writes


def main(sm) -> None:
    repo = Path(sm.scriptdir).resolve().parents[1] if hasattr(sm, "scriptdir") else Path.cwd()
    p = collect(repo, "results/beyond/benchmarks", outputs=OUTPUTS)
    cfg = sm.params.cfg
    host = host_info()
    write_text(sm.output[0], provenance_markdown("# Provenance of the beyond-the-paper tables and figure", p,
                                                 cfg["config_hash"], cfg["cores"], cfg["config"], host))
    write_json(sm.output[1], {
        "command": "make beyond", "total_wall_s": round(p.span, 1),
        "summed_job_wall_s": round(float(p.jobs["s"].sum()), 1),
        "summed_job_cpu_s": round(float(p.jobs["cpu_s"].sum()), 1), "n_jobs_benchmarked": int(len(p.jobs)),
        "cores": cfg["cores"], "commit": p.commit, "config_hash": cfg["config_hash"], "date_utc": p.date, "host": host,
        "groups": {r.group: {"jobs": int(r.jobs), "wall_s": round(float(r.wall_s), 2), "cpu_s": round(float(r.cpu_s), 2),
                             "max_job_s": round(float(r.max_job_s), 2)} for r in p.groups.itertuples()},
    })


main(snakemake)  # noqa: F821
