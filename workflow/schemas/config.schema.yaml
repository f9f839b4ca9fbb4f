$schema: "https://json-schema.org/draft/2020-12/schema"
description: myofiber pipeline configuration (config/config.yaml)
type: object
additionalProperties: false
required: [conditions, seed, replicates, loads_TB, studies, motor_units, excitation, figures]
$defs:
  override: {type: string, pattern: "^[A-Za-z_][A-Za-z0-9_]*\\*?=.+$"}
  # must list config/params/overlays/*.yaml (tests/test_workflow.py checks)
  overlay: {enum: [ca_precipitation, no_ru_feedback, no_thick_feedback, paper_literal_kb, pi20, ref_ap, ref_beta, ref_full_stroke, ref_k10, ref_madppi_srx, ref_pi_release, ref_retry, ref_start, ref_stiffness, ref_volumes, reference, ryr_shorten2007]}
  condition_name: {type: string, pattern: "^[A-Za-z0-9_.]+$"}
  condition:
    type: object
    additionalProperties: false
    properties:
      set: {enum: [paper, reference], default: paper}
      overlays: {type: array, items: {$ref: "#/$defs/overlay"}, default: []}
      overrides: {type: array, items: {$ref: "#/$defs/override"}, default: []}
  positive_number: {type: number, exclusiveMinimum: 0}
  positive_int: {type: integer, minimum: 1}
  frequencies: {type: array, minItems: 1, items: {$ref: "#/$defs/positive_number"}}
  fv_study:
    type: object
    additionalProperties: false
    required: [condition, frequencies]
    properties:
      condition: {$ref: "#/$defs/condition_name"}
      frequencies: {$ref: "#/$defs/frequencies"}
properties:
  overrides: {type: array, items: {$ref: "#/$defs/override"}, default: []}
  conditions:
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/$defs/condition_name"}
    additionalProperties: {$ref: "#/$defs/condition"}
  seed: {type: integer, minimum: 0}
  replicates:
    type: object
    additionalProperties: false
    required: [isotonic, sensitivity, reference, isometric, series]
    properties:
      isotonic: {$ref: "#/$defs/positive_int"}
      sensitivity: {$ref: "#/$defs/positive_int"}
      reference: {$ref: "#/$defs/positive_int"}
      isometric: {$ref: "#/$defs/positive_int"}
      series: {$ref: "#/$defs/positive_int"}
  loads_TB: {type: array, minItems: 1, items: {$ref: "#/$defs/positive_number"}}
  studies:
    type: object
    additionalProperties: false
    required: [frequency, phosphate, ca_precipitation, audit, sensitivity, isometric, series]
    properties:
      frequency: {$ref: "#/$defs/fv_study"}
      phosphate: {$ref: "#/$defs/fv_study"}
      ca_precipitation: {$ref: "#/$defs/fv_study"}
      audit: {$ref: "#/$defs/fv_study"}
      sensitivity:
        type: object
        additionalProperties: false
        required: [base, parameters, scales, frequencies]
        properties:
          base: {$ref: "#/$defs/condition_name"}
          parameters: {type: array, minItems: 1, items: {enum: [gamma, kmR, ka]}}
          scales: {type: array, minItems: 1, items: {$ref: "#/$defs/positive_number"}}
          frequencies: {$ref: "#/$defs/frequencies"}
      isometric:
        type: object
        additionalProperties: false
        required: [conditions, frequencies]
        properties:
          conditions: {type: array, items: {$ref: "#/$defs/condition_name"}}
          frequencies: {$ref: "#/$defs/frequencies"}
      series:
        type: object
        additionalProperties: false
        required: [conditions]
        properties:
          conditions: {type: array, items: {$ref: "#/$defs/condition_name"}}
  motor_units: {type: array, minItems: 1, items: {$ref: "#/$defs/positive_int"}}
  excitation:
    type: object
    additionalProperties: false
    required: [condition, frequencies, duration_ms, sample_ms, saturation_window_ms]
    properties:
      condition: {$ref: "#/$defs/condition_name"}
      frequencies: {$ref: "#/$defs/frequencies"}
      duration_ms: {$ref: "#/$defs/positive_number"}
      sample_ms: {$ref: "#/$defs/positive_number"}
      saturation_window_ms: {$ref: "#/$defs/positive_number"}
  figures:
    type: object
    additionalProperties: false
    required: [formats, style]
    properties:
      formats: {type: array, minItems: 1, items: {enum: [png, pdf, svg]}}
      style:
        type: object
        additionalProperties: false
        properties:
          dpi: {type: integer, minimum: 50}
          width_in: {$ref: "#/$defs/positive_number"}
          height_in: {$ref: "#/$defs/positive_number"}
          font_size: {$ref: "#/$defs/positive_number"}
          cmap: {type: string}
