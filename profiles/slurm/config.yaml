# Snakemake profile for a SLURM cluster. On the cluster (with snakemake-executor-plugin-slurm installed):
#   snakemake --profile profiles/slurm --executor slurm
# The executor is given on the command line, not here, so that `snakemake -n --profile profiles/slurm`
# also parses where the plugin is not installed (this project's locked environment; tested by
# tests/workflow/test_workflow.py::test_slurm_profile_dry_run).
jobs: 100
latency-wait: 60
retries: 1
rerun-incomplete: true
printshellcmds: true
default-resources:
  slurm_partition: "cpu"
  runtime: 120
  mem_mb: 4000
  cpus_per_task: 1
set-resources:
  dqfn_train:
    runtime: 60
  observe:
    runtime: 60
