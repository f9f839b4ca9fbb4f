# Pipeline settings (validated against workflow/schemas/config.schema.yaml).
# `snakemake --cores 2` runs everything with these; profiles/quick swaps in
# config/quick.yaml for a few-minute demonstration.

# Global one-off overrides applied to every condition (e.g. ["gamma*=0.9"]).
overrides: []

# A condition is a parameter recipe: set + overlays + overrides.  The
# sensitivity study adds `<parameter>_x<scale>` conditions on top of its base.
conditions:
  baseline: {set: paper}
  reference: {set: reference}
  pi20: {set: paper, overlays: [pi20]}
  pi20_cavail: {set: paper, overlays: [pi20, ca_precipitation]}

seed: 20260101                 # base seed; replicate seeds derive from it (MODEL.md §7)

replicates:
  isotonic: 100
  sensitivity: 32
  reference: 32                # the audit overlay's force-velocity runs
  isometric: 100
  series: 100                  # twitch and tetanus

# force-velocity load grid, in units of T0 (T0_ref = 250 pN)
loads_TB: [0.08, 0.12, 0.16, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1]

studies:
  frequency: {condition: baseline, frequencies: [20, 30, 40, 60, 80, 100]}     # Figs. 3, 5, S2
  phosphate: {condition: pi20, frequencies: [40, 100]}                           # Fig. 6
  ca_precipitation: {condition: pi20_cavail, frequencies: [100]}                 # Fig. S6
  audit: {condition: reference, frequencies: [20, 40, 80, 100]}                  # audit figure, validation
  sensitivity:                                                                   # Figs. S3-S5
    base: baseline
    parameters: [gamma, kmR, ka]
    scales: [0.8, 0.9, 1.0, 1.1, 1.2]
    frequencies: [40, 100]
  isometric: {conditions: [baseline, reference], frequencies: [20, 40, 100]}    # length-clamp force
  series: {conditions: [baseline, reference]}                                    # Fig. S1: twitch, tetanus

motor_units: [50, 100, 200, 400]   # fibres per motor unit (Figs. 4, 6)

excitation:
  condition: baseline
  frequencies: [10, 20, 30, 40, 60, 80, 100, 150, 200]   # Hz
  duration_ms: 500
  sample_ms: 0.1
  saturation_window_ms: 100    # Fig. 2c: mean R_active over the last 100 ms

figures:
  formats: [png, pdf]
  style:
    dpi: 150
    width_in: 10.0
    height_in: 7.5
    font_size: 9
    cmap: viridis
