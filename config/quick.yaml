# Quick demonstration (profiles/quick): every figure and the report in a few
# minutes, with few replicates, loads and frequencies.  Merged over
# config/config.yaml.
replicates: {isotonic: 4, sensitivity: 3, reference: 3, isometric: 4, series: 8}
loads_TB: [0.2, 0.4, 0.8]
studies:
  frequency: {condition: baseline, frequencies: [20, 40, 80, 100]}
  phosphate: {condition: pi20, frequencies: [40, 100]}
  ca_precipitation: {condition: pi20_cavail, frequencies: [100]}
  audit: {condition: reference, frequencies: [40, 100]}
  sensitivity: {base: baseline, parameters: [gamma, kmR, ka], scales: [0.8, 1.0, 1.2], frequencies: [40, 100]}
  isometric: {conditions: [baseline], frequencies: [40]}
  series: {conditions: [baseline, reference]}
excitation:
  condition: baseline
  frequencies: [20, 40, 100]
  duration_ms: 500
  sample_ms: 0.5
  saturation_window_ms: 100
