$schema: "https://json-schema.org/draft/2020-12/schema"
description: myofiber pipeline configuration (config/config.yaml)
type: object
additionalProperties: false
required: [conditions, excitation, figures]
$defs:
  condition:
    type: object
    additionalProperties: false
    properties:
      set: {enum: [paper, reference], default: paper}
      overlays: {type: array, items: {$ref: "#/$defs/overlay"}, default: []}
      overrides: {type: array, items: {type: string, pattern: "^[A-Za-z_][A-Za-z0-9_]*\\*?=.+$"}, default: []}
  # must list config/params/overlays/*.yaml (tests/test_workflow.py checks)
  overlay: {enum: [ca_precipitation, paper_literal_kb, pi20, reference]}
  positive_number: {type: number, exclusiveMinimum: 0}
properties:
  conditions:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_]+$"}
    additionalProperties: {$ref: "#/$defs/condition"}
  excitation:
    type: object
    additionalProperties: false
    required: [condition, frequencies, duration_ms, sample_ms, saturation_window_ms]
    properties:
      condition: {type: string}
      frequencies: {type: array, minItems: 1, items: {$ref: "#/$defs/positive_number"}}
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
