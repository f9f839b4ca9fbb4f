# The default calibration study at a cluster's budget (config/calibrate_cluster.yaml;
# docs/calibration.md): the same parameters, ranges and targets, with enough
# trials for a front and the twitch's timings read from 4x the replicates
# (the default study's trials read the t50 from 64 twitches, whose noise
# alone spans the band: docs/calibration.md).
# The default calibration study (`snakemake calibrate`; docs/fitting.md):
# can the paper's numbers all be met at once, by the `paper-text` set with
# its parameters inside plausible ranges and the authors' program's rules
# as off / on choices?  Parameters and ranges: those of the global
# sensitivity study (config/config.yaml, studies.global_sensitivity)
# without its negative control; the rules: every row of the `reference`
# overlay.  Where a rule sets a fitted parameter (ref_beta: q_bind,
# ref_volumes: km), it gives that value only when it is on.
name: paper_calibration_cluster
set: paper
parameters:
  - {param: gamma, scale: [0.8, 1.2]}
  - {param: kmR, scale: [0.8, 1.2]}
  - {param: ka, scale: [0.8, 1.2]}
  - {param: alpha, scale: [0.7, 1.3]}
  - {param: kon_Tn, scale: [0.7, 1.3]}
  - {param: koff_Tn, scale: [0.7, 1.3]}
  - {param: km, scale: [0.7, 1.3]}
  - {param: q_bind, scale: [0.7, 1.5]}
  - {param: kPi, scale: [0.7, 1.3]}
  - {param: kADP, scale: [0.7, 1.3]}
  - {param: q, scale: [0.8, 1.2]}
  - {param: b1_catch_a, scale: [0.7, 1.3]}
  - {param: b2_catch_a, scale: [0.7, 1.3]}
  - {overlay: ref_stiffness}
  - {overlay: ref_k10}
  - {overlay: ref_madppi_srx}
  - {overlay: ref_beta}
  - {overlay: ref_pi_release}
  - {overlay: ref_full_stroke}
  - {overlay: ref_ap}
  - {overlay: ref_volumes}
  - {overlay: ref_start}
  - {overlay: ref_retry}
# the paper's numbers, each scored by its band (config/validation_targets.yaml);
# the groups are what the trade-off figure sets against each other
targets:
  - {id: twitch_time_to_peak, group: twitch}
  - {id: twitch_t50, group: twitch}
  - {id: zero_velocity_load_f20, group: loads}
  - {id: zero_velocity_load_f40, group: loads}
  - {id: peak_efficiency, group: efficiency}
  - {id: vvmax_peak_f20, group: efficiency}
  - {id: vvmax_peak_f40, group: efficiency}
  - {id: vvmax_peak_f100, group: efficiency}
  - {id: power_ratio_tb0.08, group: power}
  - {id: power_ratio_tb0.2, group: power}
  - {id: power_ratio_tb0.4, group: power}
  - {id: efficiency_gap_pi20, group: phosphate}
# 256 twitches a trial: at the default study's 64, a trial's t50 fell inside
# its band by luck and the re-evaluation put it back at ~75 ms. A default
# trial is about 54 CPU-s (measured at the set's own point); with 2x the F-V
# replicates and 4x the twitches, some 3-4x that: 2000 trials ~ 100 CPU-h,
# about 3 h on 32 cores (an estimate).
budget:
  trials: 2000
  replicates: {isotonic: 16, series: 256}
  reevaluate: {candidates: 8, factor: 4}
frequencies: [20, 40, 100]
# the pipeline's own F-V grid (config/config.yaml loads_TB): the default study's
# point, read on that grid, met fewer targets (docs/calibration.md)
loads_TB: [0.08, 0.12, 0.16, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1]
seed: 20260101
