# Any batch scheduler with a submit command (snakemake-executor-plugin-
# cluster-generic): profiles/slurm with another executor.  Point the submit
# command at your scheduler's (e.g. "qsub -V"); the default is the
# stand-in of tests/cluster/submit.sh, which starts every job as a
# separate background process, as a scheduler would.
executor: cluster-generic
cluster-generic-submit-cmd: "tests/cluster/submit.sh"
jobs: 4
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
  runtime: 30        # minutes per job
  mem_mb: 2000
