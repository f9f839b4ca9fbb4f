# SLURM cluster: snakemake-executor-plugin-slurm is pinned in environment.txt.
#   snakemake --profile profiles/slurm
# Every simulation job is independent (no shared scratch beyond the output
# tree), minutes long, and runs in its own conda environment with
# --sdm conda (workflow/envs/myofiber.yaml); aggregation, plots and reports
# are local rules.  Set your account and partition below (or with
# --default-resources on the command line).  profiles/cluster-generic is this
# profile with another executor; tests/test_cluster.py runs the quick DAG
# through it.
executor: slurm
jobs: 200
latency-wait: 60
rerun-incomplete: true
retries: 1
printshellcmds: true
default-resources:
  slurm_account: "CHANGE_ME"
  slurm_partition: "CHANGE_ME"
  runtime: 30        # minutes per job
  mem_mb: 2000
