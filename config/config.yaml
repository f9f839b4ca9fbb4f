# Pipeline settings (validated against workflow/schemas/config.schema.yaml).
# A condition is a parameter recipe: set + overlays + one-off overrides.
conditions:
  baseline: {set: paper}
  reference: {set: reference}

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
