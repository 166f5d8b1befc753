# reward-privacy: regenerate every figure and table of the paper.
#   snakemake --cores 2                                  (the paper profile)
#   snakemake --cores 2 --configfile config/quick.yaml   (minutes)
from snakemake.utils import min_version

min_version("9.0")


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
