$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  myofiber pipeline configuration (config/config.yaml; profiles/quick merges
  config/quick.yaml over it).  config/README.md is generated from the
  descriptions below (workflow/scripts/config_readme.py).
type: object
additionalProperties: false
required: [output_root, conditions, figure_sets, seed, replicates, loads_TB, studies, protocols, excitation, validation, figures]
$defs:
  override:
    type: string
    pattern: "^[A-Za-z_][A-Za-z0-9_]*\\*?=.+$"
    description: "a one-off parameter override: NAME=VALUE, NAME=VALUE[unit] or NAME*=FACTOR"
  # must list config/params/overlays/*.yaml (tests/test_workflow.py checks)
  overlay:
    description: "the name of an overlay file config/params/overlays/NAME.yaml"
    enum: [ca_precipitation, no_ru_feedback, no_thick_feedback, paper_literal_kb, pi20, ref_ap, ref_beta, ref_full_stroke, ref_k10, ref_madppi_srx, ref_pi_release, ref_retry, ref_start, ref_stiffness, ref_volumes, reference, ryr_shorten2007]
  condition_name:
    description: "a condition name: letters, digits, '_', '-', '.', not starting with '.' or '-' (it names directories)"
    type: string
    pattern: "^[A-Za-z0-9_][A-Za-z0-9_.-]*$"
  condition:
    type: object
    additionalProperties: false
    properties:
      set: {enum: [paper, reference], default: paper, description: "the parameter set the recipe starts from"}
      overlays: {type: array, uniqueItems: true, items: {$ref: "#/$defs/overlay"}, default: [],
                 description: "overlays applied in order on top of the set"}
      overrides: {type: array, items: {$ref: "#/$defs/override"}, default: [],
                  description: "one-off overrides applied after the overlays"}
  positive_number: {type: number, exclusiveMinimum: 0}
  positive_int: {type: integer, minimum: 1}
  # the maximum is myofiber.limits.MAX_REPLICATES (tests/test_workflow.py checks)
  replicate_count: {type: integer, minimum: 1, maximum: 10000}
  frequencies:
    type: array
    minItems: 1
    uniqueItems: true
    items: {$ref: "#/$defs/positive_number"}
    description: "stimulation frequencies, Hz"
  load_grid:
    type: array
    minItems: 1
    uniqueItems: true
    items: {$ref: "#/$defs/positive_number"}
    description: "force-velocity loads as TB = T / T0"
  set_list:
    type: array
    minItems: 1
    uniqueItems: true
    items: {$ref: "#/$defs/condition_name"}
    description: "figure sets (keys of figure_sets) the study is run for"
properties:
  output_root:
    type: string
    pattern: "^[A-Za-z0-9_][A-Za-z0-9_./-]*$"
    not: {pattern: "(^|/)\\.\\.(/|$)"}
    description: "directory (relative to the workflow) under which every output is written"
  overrides:
    type: array
    items: {$ref: "#/$defs/override"}
    default: []
    description: "overrides applied to every condition, before the condition's own"
  conditions:
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/$defs/condition_name"}
    additionalProperties: {$ref: "#/$defs/condition"}
    description: "named parameter recipes; every simulation runs one condition"
  figure_sets:
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/$defs/condition_name"}
    description: >-
      figure sets, keyed by their base condition: every paper figure is built
      for each, into <output_root>/figures/<set>/, and the validation report
      has one column per set.  A set given as null is left out: a config
      merged over another (config/ci.yaml) drops one of its sets this way
    additionalProperties:
      type: [object, "null"]
      additionalProperties: false
      required: [phosphate, ca_precipitation]
      properties:
        phosphate: {$ref: "#/$defs/condition_name", description: "the set's 20 mM Pi condition (Fig. 6)"}
        ca_precipitation: {$ref: "#/$defs/condition_name",
                           description: "the set's 20 mM Pi condition with Ca precipitation (Fig. S6)"}
  seed: {type: integer, minimum: 0, description: "base seed; every replicate's seed derives from it (docs/model/engine.md)"}
  replicates:
    type: object
    additionalProperties: false
    required: [isotonic, isometric, series]
    description: "replicates per job of the figure sets' conditions"
    properties:
      isotonic: {$ref: "#/$defs/replicate_count", description: "per force-velocity load"}
      isometric: {$ref: "#/$defs/replicate_count", description: "per length-clamp frequency"}
      series: {$ref: "#/$defs/replicate_count", description: "per twitch, tetanus or twitch-control run"}
  loads_TB: {$ref: "#/$defs/load_grid"}
  studies:
    type: object
    additionalProperties:
      type: object
      description: >-
        a protocol study (docs/protocols.md): a built-in protocol swept over a
        grid, named by its key (work_loop, length_steps) or by `protocol:`; the
        study plan checks its keys against the protocol's own schema
    required: [frequency, motor_units, ca_precipitation, sensitivity, audit, isometric, series, attribution, global_sensitivity]
    description: "what each study runs (the protocol studies: docs/protocols.md)"
    properties:
      frequency:
        type: object
        additionalProperties: false
        required: [frequencies, error_bar_frequencies]
        description: "force-velocity curves per frequency (Figs. 3, 5, S2)"
        properties:
          frequencies: {$ref: "#/$defs/frequencies"}
          error_bar_frequencies: {$ref: "#/$defs/frequencies", description: "the frequencies of Fig. S2, Hz"}
      motor_units:
        type: object
        additionalProperties: false
        required: [sizes, frequencies, t1_frequency, t1_fibres]
        description: "motor units of many fibres (Figs. 4, 6)"
        properties:
          sizes: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/$defs/positive_int"},
                  description: "fibres per motor unit"}
          frequencies: {$ref: "#/$defs/frequencies"}
          t1_frequency: {$ref: "#/$defs/positive_number",
                         description: "T1 = t1_fibres x the zero-velocity load of one fibre at this frequency, Hz"}
          t1_fibres: {$ref: "#/$defs/positive_int", description: "the fibre count of T1"}
      ca_precipitation:
        type: object
        additionalProperties: false
        required: [frequency]
        description: "Ca precipitation at 20 mM Pi (Fig. S6)"
        properties:
          frequency: {$ref: "#/$defs/positive_number", description: "stimulation frequency, Hz"}
      sensitivity:
        type: object
        additionalProperties: false
        required: [sets, parameters, scales, frequencies, replicates]
        description: "one-parameter sensitivity of the force-velocity curves (Figs. S3-S5)"
        properties:
          sets: {$ref: "#/$defs/set_list"}
          parameters:
            type: object
            minProperties: 1
            propertyNames: {type: string, pattern: "^[A-Za-z_][A-Za-z0-9_]*$"}
            additionalProperties: {type: string, pattern: "^[A-Za-z0-9_]+$"}
            description: "scaled parameter -> the name of its figure"
          scales: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/$defs/positive_number"},
                   description: "factors the parameter is scaled by (1 is the set itself)"}
          frequencies: {$ref: "#/$defs/frequencies"}
          replicates: {$ref: "#/$defs/replicate_count", description: "per load of the scaled conditions"}
      audit:
        type: object
        additionalProperties: false
        required: [sets, frequencies]
        description: "the audit figure: figure sets side by side"
        properties:
          sets: {$ref: "#/$defs/set_list"}
          frequencies: {$ref: "#/$defs/frequencies"}
      isometric:
        type: object
        additionalProperties: false
        required: [frequencies]
        description: "isometric steady state (length clamp) of every figure set"
        properties:
          frequencies: {$ref: "#/$defs/frequencies"}
      series:
        type: object
        additionalProperties: false
        required: [protocols]
        description: "isometric time series of every figure set (Fig. S1)"
        properties:
          protocols:
            type: array
            minItems: 1
            uniqueItems: true
            # must equal myofiber.protocols.registry.SERIES (tests/test_protocols.py checks)
            items: {enum: [twitch, twitch_control, tetanus]}
            description: "twitch, tetanus, and twitch_control (the twitch's pre-stimulation without the spike, same seeds)"
      attribution:
        type: object
        additionalProperties: false
        required: [paper, reference, factors, frequencies, clamp_frequencies, loads_TB, replicates]
        description: "factor-by-factor attribution of the paper's text against the authors' program (docs/attribution.md)"
        properties:
          paper: {$ref: "#/$defs/condition_name", description: "the condition the one-in variants start from"}
          reference: {$ref: "#/$defs/condition_name", description: "the condition the factors compose"}
          factors:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: string, pattern: "^[A-Za-z0-9_]+$"}
            description: "overlays whose composition on the paper condition is the reference condition"
          frequencies: {$ref: "#/$defs/frequencies"}
          clamp_frequencies: {$ref: "#/$defs/frequencies", description: "length-clamp frequencies, Hz"}
          loads_TB: {$ref: "#/$defs/load_grid"}
          replicates:
            type: object
            additionalProperties: false
            required: [isotonic, isometric, series]
            description: "replicates per job of every variant"
            properties:
              isotonic: {$ref: "#/$defs/replicate_count", description: "per force-velocity load"}
              isometric: {$ref: "#/$defs/replicate_count", description: "per length-clamp frequency"}
              series: {$ref: "#/$defs/replicate_count", description: "per twitch"}
      global_sensitivity:
        type: object
        additionalProperties: false
        required: [sets, factors, trajectories, levels, outputs, frequencies, loads_TB, replicates, repeats, resamples, in_all]
        description: "Morris screening of the central claim around each set (docs/sensitivity.md)"
        properties:
          sets: {$ref: "#/$defs/set_list"}
          factors:
            type: array
            minItems: 2
            description: >-
              Morris factors, each on [0, 1]: a parameter of paper.yaml scaled
              linearly over [lo, hi] of its value in the set, or an overlay, on
              at u >= 0.5 (off: its parameters at their paper values)
            items:
              type: object
              additionalProperties: false
              oneOf: [{required: [param, scale]}, {required: [overlay]}]
              properties:
                param: {type: string, pattern: "^[A-Za-z_][A-Za-z0-9_]*$", description: "a real-valued parameter of config/params/paper.yaml"}
                scale:
                  type: array
                  minItems: 2
                  maxItems: 2
                  items: {$ref: "#/$defs/positive_number"}
                  description: "[lo, hi]: the factors the parameter is multiplied by at u = 0 and u = 1"
                overlay: {$ref: "#/$defs/overlay", description: "an overlay switched off and on"}
                why: {type: string, description: "one line: the reason for the range (shown in morris.md)"}
          trajectories: {type: integer, minimum: 2, description: "Morris trajectories (factors + 1 points each)"}
          levels: {type: integer, minimum: 2, multipleOf: 2, description: "Morris grid levels (even)"}
          outputs:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: string}
            description: >-
              validation target ids a sample point can give (the enum of
              src/myofiber/schemas/morris.schema.json); vvmax_spread and
              claim_holds are always added
          frequencies: {$ref: "#/$defs/frequencies", description: "the F-V frequencies of every point, Hz (the claim's frequencies)"}
          loads_TB: {$ref: "#/$defs/load_grid"}
          replicates:
            type: object
            additionalProperties: false
            required: [isotonic, isometric]
            description: "replicates per job of every point"
            properties:
              isotonic: {$ref: "#/$defs/replicate_count", description: "per force-velocity load"}
              isometric: {$ref: "#/$defs/replicate_count", description: "per length clamp (if an output reads one)"}
          repeats: {type: integer, minimum: 2, description: "repeats of the set's own point with independent seeds (the noise floor)"}
          resamples: {type: integer, minimum: 10, description: "bootstrap resamples of the mu* intervals and of the noise floor"}
          in_all: {type: boolean, description: "whether `all` builds the study (the quick profile: yes; the default: no, see README)"}
  protocols:
    type: object
    additionalProperties: false
    required: [files, sets, replicates]
    description: "protocol files (docs/protocols.md) run for figure sets, each with a generic figure"
    properties:
      files:
        type: array
        uniqueItems: true
        items: {type: string, pattern: "^[A-Za-z0-9_./-]+\\.ya?ml$"}
        description: "protocol files, relative to the workflow; the file stem names the output"
      sets: {$ref: "#/$defs/set_list"}
      replicates: {$ref: "#/$defs/replicate_count", description: "replicates per protocol and set"}
  excitation:
    type: object
    additionalProperties: false
    required: [frequencies, duration_ms, sample_ms, saturation_window_ms]
    description: "the excitation ODE alone, per figure set (Fig. 2)"
    properties:
      frequencies: {$ref: "#/$defs/frequencies"}
      duration_ms: {$ref: "#/$defs/positive_number", description: "run length, ms"}
      sample_ms: {$ref: "#/$defs/positive_number", description: "output sampling interval, ms"}
      saturation_window_ms: {$ref: "#/$defs/positive_number", description: "Fig. 2c averages R_active over the last window, ms"}
  calibrate:
    type: object
    additionalProperties: false
    required: [spec]
    description: "the calibration study (`snakemake calibrate`, not in `all`; docs/fitting.md)"
    properties:
      spec: {type: string, description: "the fit spec `myofiber fit` runs, relative to the workflow"}
      jobs: {type: integer, minimum: 1, default: 2, description: "worker processes of the fit"}
      figure_set:
        type: object
        additionalProperties: false
        required: [name, like]
        description: "the calibrated figure set (`snakemake calibrated`, not in `all`): figure set `like` with the fit's best point on each of its conditions"
        properties:
          name: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$", description: "the set's name (its conditions: this name in place of `like`'s)"}
          like: {type: string, description: "the figure set it copies; its base condition must run the fit spec's set and overlays"}
  validation:
    type: object
    additionalProperties: false
    required: [targets, bootstrap_seed]
    description: "the validation report (docs/model/targets.md)"
    properties:
      targets: {type: string, description: "the targets file (values, bands, checks), relative to the workflow"}
      bootstrap_seed: {type: integer, minimum: 0, description: "seed of the bootstrap resampling"}
  figures:
    type: object
    additionalProperties: false
    required: [formats, style]
    description: "figure files"
    properties:
      formats: {type: array, minItems: 1, uniqueItems: true, items: {enum: [png, pdf, svg]},
                description: "file formats of every figure (the report shows the PNGs)"}
      style:
        type: object
        additionalProperties: false
        description: "matplotlib settings"
        properties:
          # the maxima of src/myofiber/schemas/style.schema.yaml (tests/test_workflow.py checks)
          dpi: {type: integer, minimum: 50, maximum: 1200, description: "raster resolution, dots per inch"}
          width_in: {type: number, exclusiveMinimum: 0, maximum: 50, description: "figure width, inches"}
          height_in: {type: number, exclusiveMinimum: 0, maximum: 50, description: "figure height, inches"}
          font_size: {type: number, exclusiveMinimum: 0, maximum: 72, description: "font size, points"}
