# The quick profile's calibration (profiles/quick): the default study
# (paper_calibration.yaml) with 3 trials, 1-2 replicates and a short load
# grid, so the whole path runs in a couple of minutes; its answer means nothing.
name: paper_calibration_quick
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
# replicates sized by the noise that decides each target: the twitch's
# timings need the most (the t50's sem is ~19 ms at n = 100 against a band
# 12.6-23.4 ms wide, so a trial reads its mean, and the re-evaluation its sem)
budget:
  trials: 3
  replicates: {isotonic: 1, series: 2}
  reevaluate: {candidates: 1, factor: 2}
frequencies: [20, 40, 100]
loads_TB: [0.08, 0.2, 0.4, 0.8]
seed: 20260101
