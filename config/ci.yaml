# CI's quick DAG (tests/test_cluster.py): merged over config/quick.yaml,
#   snakemake --configfile config/quick.yaml config/ci.yaml
# The same DAG shape as the quick profile (every figure of a figure set,
# the report, the attribution, the Morris path, the crate) with less
# simulation and fewer jobs: one figure set instead of two (the second would
# run the same rules again with the authors' parameters), two attribution
# factors instead of ten and the schema's smallest Morris design.  The
# numbers it gives are too noisy to read; it checks that everything builds.
# Its own output root.
output_root: results/ci
figure_sets: {authors-code: null}
replicates: {isotonic: 2, isometric: 2, series: 2}
# the attribution's reference: the paper's text with two of the program's rules
conditions:
  ci-reference: {set: paper, overlays: [ref_full_stroke, ref_k10]}
studies:
  sensitivity: {replicates: 2}
  audit: {sets: [paper-text]}
  attribution:
    reference: ci-reference
    factors: [ref_full_stroke, ref_k10]
    replicates: {isotonic: 2, isometric: 2, series: 2}
  global_sensitivity:
    factors:
      - {param: kPi, scale: [0.7, 1.3], why: "Pi release rate"}
      - {overlay: ref_full_stroke, why: "the rule that decides the claim"}
    trajectories: 2
    replicates: {isotonic: 2, isometric: 2}
    repeats: 2
    resamples: 50
