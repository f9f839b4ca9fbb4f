$schema: "https://json-schema.org/draft/2020-12/schema"
title: myofiber validation targets (docs/model/targets.md)
description: >
  The targets `myofiber validate --targets` scores. The code holds only the
  statistics; each target names its statistic, the role it reads (mapped to a
  condition by `--columns`), the frequencies/loads/sizes it needs, the paper's
  value and the band.
type: object
additionalProperties: false
required: [targets]
properties:
  bootstrap:
    type: object
    additionalProperties: false
    description: Bootstrap over replicates (resampled with one index vector per replicate count).
    properties:
      resamples: {type: integer, minimum: 10, maximum: 100000, description: number of bootstrap resamples}
      interval: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "coverage of the percentile interval used by `decide: interval`"}
  targets:
    type: array
    minItems: 1
    items: {$ref: "#/$defs/target"}
$defs:
  frequency: {type: number, exclusiveMinimum: 0, description: stimulation frequency in Hz}
  target:
    type: object
    additionalProperties: false
    required: [id, label, statistic, unit, paper, where]
    properties:
      id: {type: string, pattern: "^[A-Za-z0-9_.]+$", description: "stable identifier (JSON rows, tests, attribution)"}
      label: {type: string, description: row label in the report}
      statistic:
        description: >
          the generic statistic that computes the value: one registered in
          myofiber.validation.statistics (validation.targets.schema() fills in
          their names as this enum when it loads the schema)
        type: string
      role: {type: string, default: base, description: "role read from the column (e.g. base, phosphate, ca_precipitation); --columns maps it to a condition"}
      unit: {type: string, description: unit of the value}
      paper: {type: string, description: the paper's value as stated}
      where: {type: string, description: figure or section of the paper}
      metric: {enum: [time_to_peak, t50, return_time], description: "twitch: which timing metric (docs/model/observables.md)"}
      paired_control: {type: boolean, description: "twitch: subtract the unstimulated twitch of the same seeds replicate by replicate"}
      control_role: {type: string, description: "twitch with paired_control: role of the control file (default: twitch_control if the column maps it, else the target's role)"}
      frequency: {$ref: "#/$defs/frequency", description: "the F-V or clamp frequency; left out for eta_peak/vb_peak: the frequency with the largest peak efficiency"}
      frequencies:
        type: array
        items: {$ref: "#/$defs/frequency"}
        minItems: 2
        maxItems: 2
        description: "power_ratio, efficiency_gap: [numerator, denominator] frequencies"
      parameter: {enum: [Vmax, a_over_T0, b, T0], description: "hill: the fitted parameter of (T + a)(v + b) = (T0 + a) b reported"}
      tb: {type: number, exclusiveMinimum: 0, description: "power_ratio: load as a fraction of T0_ref (must be on the load grid)"}
      fibres: {type: integer, minimum: 1, description: "motor_unit: fibres per motor unit"}
      t1:
        type: object
        additionalProperties: false
        required: [frequency, scale]
        description: "motor_unit: T1 = scale x the zero-velocity load of `role` at `frequency`"
        properties:
          role: {type: string}
          frequency: {$ref: "#/$defs/frequency"}
          scale: {type: number, exclusiveMinimum: 0}
      velocity: {type: number, minimum: 0, description: "rf_above: velocity threshold, nm/s"}
      plateau_from: {type: number, exclusiveMinimum: 0, description: "efficiency_vs_frequency: frequency (Hz) from which the peak is flat"}
      tolerance: {type: number, minimum: 0, description: "efficiency_vs_frequency: largest spread of the plateau"}
      band:
        type: object
        additionalProperties: false
        description: "pass/miss band: center with rel or abs, or lo and/or hi; text overrides the printed band"
        properties:
          center: {type: number}
          rel: {type: number, exclusiveMinimum: 0}
          abs: {type: number, exclusiveMinimum: 0}
          lo: {type: number}
          hi: {type: number}
          text: {type: string}
        oneOf:
          - required: [center, rel]
            not: {anyOf: [{required: [abs]}, {required: [lo]}, {required: [hi]}]}
          - required: [center, abs]
            not: {anyOf: [{required: [rel]}, {required: [lo]}, {required: [hi]}]}
          - anyOf: [{required: [lo]}, {required: [hi]}]
            not: {anyOf: [{required: [center]}, {required: [rel]}, {required: [abs]}]}
      check: {type: string, description: "a qualitative check (efficiency_vs_frequency, fenn): its wording"}
      decide:
        enum: [point, interval]
        default: point
        description: "point: the estimate against the band; interval: scored only if the bootstrap interval lies wholly inside or outside"
      known_miss: {type: string, description: "doc explaining a miss the project knows (path in the repository)"}
