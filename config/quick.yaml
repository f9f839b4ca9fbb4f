# Quick demonstration (profiles/quick): every figure, the report and the
# attribution in a few minutes, with few replicates, loads and frequencies.
# Merged over config/config.yaml; writes under its own output root, so it
# never touches the results of a full run.
output_root: results/quick
replicates: {isotonic: 4, isometric: 4, series: 8}
loads_TB: [0.2, 0.4, 0.8]
studies:
  frequency: {frequencies: [20, 40, 100], error_bar_frequencies: [40, 100]}
  sensitivity: {sets: [paper-text], scales: [0.8, 1.0, 1.2], frequencies: [40], replicates: 3}
  audit: {sets: [paper-text, authors-code], frequencies: [40, 100]}
  isometric: {frequencies: [40]}
  attribution:
    frequencies: [40]
    clamp_frequencies: [40]
    loads_TB: [0.2, 0.8]
    replicates: {isotonic: 2, isometric: 2, series: 4}
  global_sensitivity:           # in `all` here: a tiny version, so CI runs the whole path
    sets: [paper-text]
    factors:
      - {param: q_bind, scale: [0.7, 1.5], why: "binding-well stiffness in beta"}
      - {param: kPi, scale: [0.7, 1.3], why: "Pi release rate"}
      - {overlay: ref_full_stroke, why: "the rule that decides the claim"}
      - {param: tetanus_frequency, scale: [0.7, 1.3], why: "negative control: no F-V or clamp protocol reads it"}
    trajectories: 2
    outputs: [vvmax_peak_f40, vvmax_peak_f100, eta_peak_f40, clamp_force_f40]
    frequencies: [40, 100]
    loads_TB: [0.04, 0.12, 0.3, 0.6]
    replicates: {isotonic: 3, isometric: 4}
    repeats: 3
    resamples: 200
    in_all: true
  work_loop: {sets: [paper-text], phases: [-0.1], frequencies: [40, 100], cycles: 2, loop_frequencies: [40, 100],
              replicates: 2}
  length_steps: {sets: [paper-text], steps_nm: [-4, 2], replicates: 2}
protocols: {files: [config/protocols/doublet.yaml], sets: [paper-text], replicates: 2}
excitation:
  frequencies: [20, 40, 100]
  duration_ms: 500
  sample_ms: 0.5
calibrate: {spec: config/fit/paper_calibration_quick.yaml, jobs: 2}
