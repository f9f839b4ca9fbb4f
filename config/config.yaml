# Pipeline settings, validated against workflow/schemas/config.schema.yaml;
# config/README.md describes every key.  `snakemake --cores 2` runs everything
# with these; profiles/quick merges config/quick.yaml over them.

# Every output of the DAG lives under this directory.
output_root: results

# Global one-off overrides applied to every condition (e.g. ["gamma*=0.9"]).
overrides: []

# A condition is a parameter recipe: set + overlays + overrides.  The
# sensitivity and attribution studies generate more conditions from these.
# Names say what a condition holds: `paper-text` runs the paper's text (the
# `paper` parameter set), `authors-code` the authors' released program (the
# `reference` parameter set, docs/model/reference-set.md).
conditions:
  paper-text: {set: paper}
  authors-code: {set: reference}
  paper-text_pi20: {set: paper, overlays: [pi20]}
  paper-text_pi20_cavail: {set: paper, overlays: [pi20, ca_precipitation]}
  authors-code_pi20: {set: reference, overlays: [pi20]}
  authors-code_pi20_cavail: {set: reference, overlays: [pi20, ca_precipitation]}

# Figure sets: every figure of the paper is built for each, into
# <output_root>/figures/<set>/.  A set names its base condition and the
# conditions that play the other roles of the paper's studies.
figure_sets:
  paper-text: {phosphate: paper-text_pi20, ca_precipitation: paper-text_pi20_cavail}
  authors-code: {phosphate: authors-code_pi20, ca_precipitation: authors-code_pi20_cavail}

seed: 20260101                 # base seed; replicate seeds derive from it (docs/model/engine.md)

# Counts are sized so that the whole default DAG runs in well under an hour
# on 2 cores (README, "Measured full run"); the sems they give are in the
# validation report and the attribution table.
replicates:
  isotonic: 64
  isometric: 100
  series: 100                  # twitch, tetanus and the twitch's no-stimulus control

# force-velocity load grid, in units of T0 (T0_ref = 250 pN)
loads_TB: [0.08, 0.12, 0.16, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1]

studies:
  frequency: {frequencies: [20, 30, 40, 60, 80, 100], error_bar_frequencies: [40, 100]}  # Figs. 3, 5, S2
  motor_units: {sizes: [50, 100, 200, 400], frequencies: [40, 100], t1_frequency: 100, t1_fibres: 100}  # Figs. 4, 6
  ca_precipitation: {frequency: 100}                                             # Fig. S6
  sensitivity:                                                                   # Figs. S3-S5
    sets: [paper-text]
    parameters: {gamma: figS3, kmR: figS4, ka: figS5}
    scales: [0.8, 0.9, 1.0, 1.1, 1.2]
    frequencies: [40, 100]
    replicates: 16
  audit: {sets: [paper-text, authors-code], frequencies: [40, 100]}             # audit figure
  isometric: {frequencies: [20, 40, 100]}                                        # length-clamp force
  series: {protocols: [twitch, tetanus, twitch_control]}                         # Fig. S1; twitch control
  attribution:                                                                   # docs/attribution.md: factor by factor
    paper: paper-text
    reference: authors-code
    factors: [ref_stiffness, ref_k10, ref_madppi_srx, ref_beta, ref_pi_release, ref_full_stroke, ref_ap,
              ref_volumes, ref_start, ref_retry]
    frequencies: [20, 40, 100]
    clamp_frequencies: [20, 40]
    loads_TB: [0.04, 0.08, 0.12, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0, 1.1]
    replicates: {isotonic: 24, isometric: 32, series: 200}
  global_sensitivity:                                                            # docs/sensitivity.md: Morris screening
    # Not part of `all` (42 min on 2 cores, measured: README); docs/sensitivity.md.
    # A factor scales a parameter over a range (a multiplicative `scale`) or
    # switches an overlay off / on; `why` gives the range's reason.
    sets: [paper-text, authors-code]
    factors:
      - {param: gamma, scale: [0.8, 1.2], why: "RyR allosteric factor (Fig. S3): the paper's own +-20% scan"}
      - {param: kmR, scale: [0.8, 1.2], why: "RyR closing rate k-R (Fig. S4): the paper's own +-20% scan"}
      - {param: ka, scale: [0.8, 1.2], why: "SR release permeability (Fig. S5): the paper's own +-20% scan"}
      - {param: alpha, scale: [0.7, 1.3], why: "DHPR sensor rate: a fitted rate, +-30%"}
      - {param: kon_Tn, scale: [0.7, 1.3], why: "troponin Ca binding: a literature rate, +-30%"}
      - {param: koff_Tn, scale: [0.7, 1.3], why: "troponin Ca unbinding: a literature rate, +-30%"}
      - {param: km, scale: [0.7, 1.3], why: "SERCA pump flux: +-30% (the program's km differs by 1.6%)"}
      - {param: q_bind, scale: [0.7, 1.5], why: "binding-well stiffness in beta: up to the program's 3 from the paper's 2 pN/nm"}
      - {param: kPi, scale: [0.7, 1.3], why: "Pi release rate (Table 2): +-30%"}
      - {param: kADP, scale: [0.7, 1.3], why: "ADP release, the detachment of AM.ADP (Table 2): +-30%"}
      - {param: q, scale: [0.8, 1.2], why: "cross-bridge stiffness (Table 2): +-20%, a measured stiffness"}
      - {param: b1_catch_a, scale: [0.7, 1.3], why: "catch amplitude of the AM*ADP.Pi rupture: +-30%"}
      - {param: b2_catch_a, scale: [0.7, 1.3], why: "catch amplitude of the AM*ADP rupture: +-30%"}
      - {overlay: ref_full_stroke, why: "the rule that decides the claim in the attribution study (docs/model/reference-set.md)"}
      - {param: tetanus_frequency, scale: [0.7, 1.3], why: "negative control: no F-V or clamp protocol reads it"}
    trajectories: 5
    levels: 4
    outputs: [vvmax_peak_f20, vvmax_peak_f40, vvmax_peak_f100, eta_peak_f40, clamp_force_f40]
    frequencies: [20, 40, 100]
    loads_TB: [0.04, 0.08, 0.12, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0]
    replicates: {isotonic: 12, isometric: 16}
    repeats: 10
    resamples: 1000
    in_all: false
  work_loop:                                                                     # docs/protocols.md: imposed length change
    sets: [paper-text, authors-code]
    cycle_hz: 5            # mouse soleus: maximum power, 34 W/kg, at 5 Hz cycles (J Exp Biol 198:491, 1995)
    amplitude_nm: 30       # 60 nm peak to peak = 4.7% of a 1.29 um half-sarcomere (soleus at 2.58 um, ibid.); Josephson 1985 (J Exp Biol 114:493): 5.5%; dogfish red fibres (J Exp Biol 185:195): 7%
    duty: 0.33             # burst length, fraction of a cycle: 33% in slow (red) dogfish fibres at 40 Hz (J Exp Biol 185:195)
    phases: [-0.3, -0.2, -0.1, 0.0]   # burst onset from the start of shortening, fraction of a cycle (< 0: during the stretch; the best power needs the burst to start during the stretch, ibid.; Josephson 1985: twitch onset at the onset of shortening)
    frequencies: [20, 30, 40, 60, 80, 100]
    cycles: 5              # cycles after the pre-stimulation clamp; the first settles (the protocol's analysis)
    loop_frequencies: [20, 40, 100]
    loop_phase: -0.1
    replicates: 32
  length_steps:                                                                  # docs/protocols.md: Ford, Huxley & Simmons 1977
    sets: [paper-text, authors-code]
    frequency: 100
    steps_nm: [-10, -8, -6, -5, -4, -3, -2, -1, 1, 2, 4]
    replicates: 32

# Protocol files run for figure sets (docs/protocols.md): each into
# <output_root>/protocols/<set>/<file stem>.nc with a generic figure.  A new
# experiment that uses the existing modes is one YAML file and a line here.
protocols:
  files: [config/protocols/doublet.yaml, config/protocols/singlet.yaml, config/protocols/ramp_release.yaml]
  sets: [paper-text, authors-code]
  replicates: 32

excitation:
  frequencies: [10, 20, 30, 40, 60, 80, 100, 150, 200]   # Hz
  duration_ms: 500
  sample_ms: 0.1
  saturation_window_ms: 100    # Fig. 2c: mean R_active over the last 100 ms

# The calibration study (`snakemake calibrate`, not in `all`): can the paper's
# numbers all be met at once?  The fit spec names the parameters, ranges,
# targets and budget (docs/fitting.md).
calibrate:
  spec: config/fit/paper_calibration.yaml
  jobs: 2
  # `snakemake calibrated`: the figure set `like` with the fit's best point on
  # each of its conditions, and the validation report with its column
  figure_set: {name: paper-calibrated, like: paper-text}

validation:
  targets: config/validation_targets.yaml
  bootstrap_seed: 0

figures:
  formats: [png, pdf]
  style:
    dpi: 150
    width_in: 10.0
    height_in: 7.5
    font_size: 9
