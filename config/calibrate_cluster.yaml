# The calibration study at a cluster's budget: merged over config/config.yaml,
#   snakemake calibrate --profile profiles/slurm --configfile config/calibrate_cluster.yaml
# one fit job with 32 worker processes on one node; more workers on other
# nodes may join the same study (docs/fitting.md, "Beyond one machine").
# Its own output root, so the default study's results stay.
output_root: results/calibrate_cluster
calibrate: {spec: config/fit/paper_calibration_cluster.yaml, jobs: 32}
