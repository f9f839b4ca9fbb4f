# A fit to a user's force trace (docs/fitting.md, "Data targets"): ka from
# the rise of trace_kPa.csv under the protocol train40.yaml, the stress in
# kPa fitted as its ratio to the last row (t = 300 ms), the model's force
# likewise, so no cross-section is needed.
name: trace_data_example
set: paper
parameters:
  - {param: ka, scale: [0.8, 1.5]}
targets:
  - id: trace_40hz
    data: force_trace
    file: trace_kPa.csv
    protocol: train40.yaml        # a protocol file beside this one, or a built-in name (twitch, ...)
    normalise: {force: {by: row, row: 5}}
budget:
  trials: 20
  replicates: {series: 16}
seed: 1
