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
# Batch the simulation jobs: one submission runs up to 8 of them (any 8:
# they need not depend on each other), so 8 jobs share one Snakemake
# start-up on the node.  Its resources are the sum over the jobs it runs at
# once (Snakemake's group resources; the jobs beyond its cores wait their
# turn inside it); a parameter edit still reruns only the jobs that read it.
# The fit (calibrate_fit) stays a job of its own.
groups:
  - excitation=sim
  - isotonic=sim
  - isometric=sim
  - series=sim
  - gsa_point=sim
  - protocol=sim
  - protocol_study=sim
group-components:
  - sim=8
default-resources:
  slurm_account: "CHANGE_ME"
  slurm_partition: "CHANGE_ME"
  runtime: 30        # minutes per job
  mem_mb: 2000
