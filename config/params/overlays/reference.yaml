# The authors' released implementation wherever it differs from the paper
# (MODEL.md §11).  Applied on top of `paper`.
name: reference
description: >-
  The authors' MATLAB program where it differs from the paper (MODEL.md §11):
  EA used as element stiffness, grounding spring and 77 motors, k10 = 500,
  M.ADP.Pi -> SRX, beta from q = 3, Pi-dependent Pi release with [Pi] = 5 uM,
  rupture-only at full stroke in AM*ADP.Pi, decay-only action potential,
  unrounded volumes and km, no rest equilibration, A(0) = 5 uM, early-slip retry.
set:
  k_thin: 22725.0
  k_thick: 45813.0
  k_anchor: 45813.0
  motor_on_anchor: true
  Nm: 77
  k10: 500.0
  madppi_srx_factor: 0.01
  q_bind: 3.0
  kPi_Pi_scale: 2.555
  Pi: 0.005
  full_stroke_pi_rupture_only: true
  ap_decay_only: true
  ap_window: 4.0
  Vol_TMP: 0.0082080
  Vol_BMP: 0.812592
  Vol_TSR: 0.000432
  Vol_GSR: 0.042768
  km: 2.4375
  rest_duration: 0.0
  init_A: 5.0
  early_slip_retry: true
