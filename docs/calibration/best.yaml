# written by `myofiber fit`: an overlay file; run the fitted model with
#   myofiber twitch --set paper --overlay best.yaml ...
# spec config/fit/paper_calibration.yaml (sha256 20f2d4c3a2ed3b0f), seed 20260101, parameters hash f993451783d8607a;
# the provenance in full: fit.json
name: paper_calibration_best
description: best point of the fit 'paper_calibration' (fit.json beside this file),
  on the set 'paper'
include:
- ref_stiffness
- ref_pi_release
- ref_full_stroke
- ref_ap
- ref_volumes
- ref_start
- ref_retry
set:
  gamma: 0.1994761917035128
  kmR: 951.9775693464062
  ka: 50.89610365896102
  alpha: 0.2331657614328816
  kon_Tn: 0.08341508777278113
  koff_Tn: 0.10458307002409682
  q_bind: 3.2331585523729895
  kPi: 223.67533509092263
  kADP: 373.4680433970767
  q: 2.224551364910926
  b1_catch_a: 175.67962179214112
  b2_catch_a: 227.29496204436768
