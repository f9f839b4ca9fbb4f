# SLURM cluster: pip install snakemake-executor-plugin-slurm (pinned in
# environment.txt), then
#   snakemake --profile profiles/slurm
# Every simulation job is independent (no shared scratch), one core, a few
# minutes; the DAG is the same as on one machine.  Set your account and
# partition below (or with --default-resources on the command line).
executor: slurm
jobs: 200
latency-wait: 60
rerun-incomplete: true
retries: 1
default-resources:
  slurm_account: "CHANGE_ME"
  slurm_partition: "CHANGE_ME"
  runtime: 30        # minutes per job
  mem_mb: 2000
  cpus_per_task: 1
