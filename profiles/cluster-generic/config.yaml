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
default-resources:
  runtime: 30        # minutes per job
  mem_mb: 2000
