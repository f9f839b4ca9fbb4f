name: train40
description: >-
  A 40 Hz train from rest after a 20 ms length clamp, 300 ms: the protocol
  of the example force trace (trace_kPa.csv)
time_origin: stimulus
record_ms: 1
phases:
  - name: pre
    duration_ms: 20
    control: {mode: length}
  - name: stimulus
    duration_ms: 300
    control: {mode: length}
    stimulus: {train: {frequency_hz: 40}}
