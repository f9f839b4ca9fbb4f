# A fit to a user's force-velocity table (docs/fitting.md, "Data targets"):
# q_bind and gamma from the velocities of fv_40hz.csv at 40 Hz, its loads
# given as P/P0 and read as fractions of the model's T0_ref.
name: fv_data_example
set: paper
parameters:
  - {param: q_bind, scale: [0.8, 1.5]}
  - {param: gamma, range: [0.2, 0.5]}
targets:
  - id: fv_40hz
    data: force_velocity
    file: fv_40hz.csv             # beside this file
    frequency: 40
    normalise: {load: {by: T0_ref}}
budget:
  trials: 30
  replicates: {isotonic: 8}
seed: 1
