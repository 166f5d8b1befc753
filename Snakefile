# reward-privacy: regenerate every figure and table of the paper.
#   snakemake --cores 2                                  (the paper profile)
#   snakemake --cores 2 --configfile config/quick.yaml   (minutes)
import sys
from pathlib import Path

from snakemake.utils import min_version

min_version("9.0")

sys.path.insert(0, str(Path(workflow.basedir) / "workflow"))
import snakemake_timers  # noqa: E402

snakemake_timers.install()  # one pending scheduler wake-up: Snakemake's own timers pile up and spin its loop


configfile: "config/paper.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/mdps.smk"
include: "workflow/rules/plan.smk"
include: "workflow/rules/observe.smk"
include: "workflow/rules/dqfn.smk"
include: "workflow/rules/aggregate.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/protocol.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/reports.smk"


rule all:
    default_target: True
    input:
        get_paper_targets(),
