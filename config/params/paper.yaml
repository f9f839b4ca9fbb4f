# The `paper` parameter set (the default): MODEL.md with the paper's tables,
# gaps filled as MODEL.md states.  Every entry: value, unit, group, source,
# and a constraint checked on load (positive: > 0, positive_or_inf: > 0 or
# .inf where inf has a declared meaning, nonnegative: >= 0,
# fraction: in [0, 1], any).  `value: null` marks a derived parameter; its
# `derived` field says how it is computed when the set is resolved.
#
# Groups say which part of the model reads a parameter; the pipeline gives a
# job only the groups it uses, so editing a motor rate does not rerun the
# excitation figures.
#   excitation          sections 1-4 and 10 (ms, uM, um^3, mV)
#   excitation_numerics integrator settings of the excitation ODE (section 7)
#   mechanics           section 5 (pN, nm)
#   motors              section 6 (s, pN, nm)
#   simulation          section 7 (event loop, guard, slip, retry)
#   protocol            section 8
#   observables         section 9
name: paper
description: >-
  Xu & Chen 2026 (Biophys. J.), parameters of Tables 1, 2, S1, S2 with the
  gaps filled as MODEL.md sections 1-10 state.
parameters:
  # --- 1. Membrane potential -------------------------------------------------
  V0:            {value: -80.0, unit: mV, group: excitation, constraint: any, source: "MODEL.md §1; Table 1"}
  V_amp:         {value: 115.0, unit: mV, group: excitation, constraint: positive, source: "MODEL.md §1 (Va - V0 = 35 - (-80))"}
  ap_t_peak:     {value: 0.5, unit: ms, group: excitation, constraint: nonnegative, source: "MODEL.md §1"}
  ap_rise_rate:  {value: 6.0, unit: 1/ms, group: excitation, constraint: positive, source: "MODEL.md §1"}
  ap_decay_rate: {value: 1.5, unit: 1/ms, group: excitation, constraint: positive, source: "MODEL.md §1"}
  ap_decay_only: {value: false, unit: "1", group: excitation, constraint: any, source: "MODEL.md §1, §11 (reference: decay-only waveform)"}
  ap_window:     {value: .inf, unit: ms, group: excitation, constraint: positive_or_inf, source: "MODEL.md §1 (reference: 4 ms of each period; paper: the whole period)"}
  # --- 2. DHPR-RyR (Rios) ----------------------------------------------------
  alpha:   {value: 0.2, unit: 1/ms, group: excitation, constraint: positive, source: "MODEL.md §2; Table S2"}
  V_bar:   {value: -20.0, unit: mV, group: excitation, constraint: any, source: "MODEL.md §2; Table S2"}
  K_V:     {value: 4.5, unit: mV, group: excitation, constraint: positive, source: "MODEL.md §2; Table S2"}
  gamma:   {value: 0.175, unit: "1", group: excitation, constraint: positive, source: "MODEL.md §2; Table 1"}
  kR:      {value: 0.002, unit: 1/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §2; Table 1"}
  kmR:     {value: 900.0, unit: 1/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §2; Table 1 (k-R)"}
  # --- 3. Calcium, magnesium, buffers ----------------------------------------
  Vol_TMP: {value: 0.008, unit: um^3, group: excitation, constraint: positive, source: "MODEL.md §3; Table 1"}
  Vol_BMP: {value: 0.8, unit: um^3, group: excitation, constraint: positive, source: "MODEL.md §3; Table 1"}
  Vol_TSR: {value: 0.0004, unit: um^3, group: excitation, constraint: positive, source: "MODEL.md §3; Table 1"}
  Vol_GSR: {value: 0.04, unit: um^3, group: excitation, constraint: positive, source: "MODEL.md §3; Table 1"}
  ka:      {value: 60.0, unit: um^3/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table 1"}
  kp:      {value: 4.0e-5, unit: um^3/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table 1"}
  km:      {value: 2.4, unit: uM*um^3/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table 1 (unit corrected)"}
  c0:      {value: 1.0, unit: uM, group: excitation, constraint: positive, source: "MODEL.md §3; Table 1"}
  tauCa:   {value: 0.75, unit: um^3/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table 1"}
  tauATP:  {value: 0.375, unit: um^3/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table 1"}
  tauMg:   {value: 1.5, unit: um^3/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table 1"}
  kon_CaATP:  {value: 0.15, unit: 1/(uM*ms), group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table S1"}
  koff_CaATP: {value: 30.0, unit: 1/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table S1"}
  kon_MgATP:  {value: 0.0015, unit: 1/(uM*ms), group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table S1"}
  koff_MgATP: {value: 0.15, unit: 1/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table S1"}
  kon_PaCa:   {value: 0.0, unit: 1/(uM*ms), group: excitation, constraint: nonnegative, source: "MODEL.md §3 (slow fibre: no parvalbumin)"}
  koff_PaCa:  {value: 0.0, unit: 1/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §3"}
  kon_PaMg:   {value: 0.0, unit: 1/(uM*ms), group: excitation, constraint: nonnegative, source: "MODEL.md §3"}
  koff_PaMg:  {value: 0.0, unit: 1/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §3"}
  Pa_tot:     {value: 1500.0, unit: uM, group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table S1"}
  kon_Cs:     {value: 1.25e-5, unit: 1/(uM*ms), group: excitation, constraint: nonnegative, source: "MODEL.md §3 (paper prints 1.2e-5)"}
  koff_Cs:    {value: 0.01, unit: 1/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table S1"}
  Cs_tot:     {value: 31000.0, unit: uM, group: excitation, constraint: nonnegative, source: "MODEL.md §3; Table S1"}
  # --- 4. Regulatory units ---------------------------------------------------
  Tn_tot:     {value: 140.0, unit: uM, group: excitation, constraint: positive, source: "MODEL.md §4; Table S1"}
  kon_Tn:     {value: 0.0885, unit: 1/(uM*ms), group: excitation, constraint: nonnegative, source: "MODEL.md §4 (k+Ca)"}
  koff_Tn:    {value: 0.115, unit: 1/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §4 (k-Ca)"}
  ke:         {value: 0.15, unit: 1/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §4; Table 1"}
  kb2:        {value: 0.05, unit: 1/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §4 (D2 -> T2; cited model and authors' program)"}
  kb1:        {value: 0.15, unit: 1/ms, group: excitation, constraint: nonnegative, source: "MODEL.md §4 (D1 -> T1, D0 -> T0)"}
  c_avail:    {value: 1.0, unit: "1", group: excitation, constraint: nonnegative, source: "MODEL.md §4 (Fig. S6 uses 0.71)"}
  # --- 10. Initial excitation state ------------------------------------------
  init_Ca_MP:  {value: 35.0, unit: uM, group: excitation, constraint: nonnegative, source: "MODEL.md §10"}
  init_Ca_SR:  {value: 1480.0, unit: uM, group: excitation, constraint: nonnegative, source: "MODEL.md §10"}
  init_CsCa:   {value: 14300.0, unit: uM, group: excitation, constraint: nonnegative, source: "MODEL.md §10"}
  init_CaATP:  {value: 50.0, unit: uM, group: excitation, constraint: nonnegative, source: "MODEL.md §10"}
  init_MgATP:  {value: 1000.0, unit: uM, group: excitation, constraint: nonnegative, source: "MODEL.md §10"}
  init_ATP:    {value: 1000.0, unit: uM, group: excitation, constraint: nonnegative, source: "MODEL.md §10"}
  init_Mg:     {value: 1000.0, unit: uM, group: excitation, constraint: nonnegative, source: "MODEL.md §10"}
  init_PaCa:   {value: 10.0, unit: uM, group: excitation, constraint: nonnegative, source: "MODEL.md §10"}
  init_PaMg:   {value: 50.0, unit: uM, group: excitation, constraint: nonnegative, source: "MODEL.md §10"}
  init_A:      {value: null, derived: "Tn_tot * Na / N_sites", unit: uM, group: excitation, constraint: nonnegative, source: "MODEL.md §10 (reference: 5)"}
  rest_duration: {value: 2000.0, unit: ms, group: excitation, constraint: nonnegative, source: "MODEL.md §8 (reference: 0, no rest equilibration)"}
  # --- excitation integrator (section 7) -------------------------------------
  h_max:       {value: 0.05, unit: ms, group: excitation_numerics, constraint: positive, source: "MODEL.md §7 (excitation grid step)"}
  h_ap:        {value: 0.01, unit: ms, group: excitation_numerics, constraint: positive, source: "MODEL.md §7 (finer step while an action potential is on; project choice)"}
  ap_fine_window: {value: 1.5, unit: ms, group: excitation_numerics, constraint: nonnegative, source: "MODEL.md §7 (length of the fine-step window after each spike onset; project choice)"}
  h_rest:      {value: 1.0, unit: ms, group: excitation_numerics, constraint: positive, source: "project choice: step of the rest equilibration (L-stable, no spike)"}
  # --- 5. Mechanics ----------------------------------------------------------
  Nm:        {value: 76, unit: "1", group: mechanics, constraint: positive, source: "MODEL.md §5; Table 2 (reference: 77)"}
  Na:        {value: 5, unit: "1", group: mechanics, constraint: nonnegative, source: "MODEL.md §6; Table 2"}
  N_sites:   {value: 223, unit: "1", group: mechanics, constraint: positive, source: "MODEL.md §5 (authors' geometry)"}
  lm:        {value: 14.3, unit: nm, group: mechanics, constraint: positive, source: "MODEL.md §5; Table 2"}
  la:        {value: 5.5, unit: nm, group: mechanics, constraint: positive, source: "MODEL.md §5; Table 2"}
  EA_thick:  {value: 46000.0, unit: pN, group: mechanics, constraint: positive, source: "MODEL.md §5; Table 2"}
  EA_thin:   {value: 23000.0, unit: pN, group: mechanics, constraint: positive, source: "MODEL.md §5; Table 2"}
  k_thick:   {value: null, derived: "EA_thick / lm", unit: pN/nm, group: mechanics, constraint: positive, source: "MODEL.md §5, §11 (reference: 45813)"}
  k_thin:    {value: null, derived: "EA_thin / la", unit: pN/nm, group: mechanics, constraint: positive, source: "MODEL.md §5, §11 (reference: 22725)"}
  k_anchor:  {value: .inf, unit: pN/nm, group: mechanics, constraint: positive_or_inf, source: "MODEL.md §11 (inf: M-line node fixed; reference: 45813 spring to ground)"}
  motor_on_anchor: {value: false, unit: "1", group: mechanics, constraint: any, source: "MODEL.md §11 (reference: a motor on the anchored node)"}
  q:         {value: 2.0, unit: pN/nm, group: mechanics, constraint: positive, source: "MODEL.md §5; Table 2"}
  # --- 6. Myosin cycle -------------------------------------------------------
  k01:    {value: 200.0, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6; Table 2"}
  k10:    {value: 1000.0, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6; Table 2 (reference: 500)"}
  T01:    {value: 40.0, unit: pN, group: motors, constraint: positive, source: "MODEL.md §6; Table 2"}
  kh:     {value: 150.0, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6; Table 2"}
  xi:     {value: 200.0, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6; Table 2"}
  kBT:    {value: 4.14, unit: pN*nm, group: motors, constraint: positive, source: "MODEL.md §6; Table S2"}
  q_bind: {value: null, derived: "q", unit: pN/nm, group: motors, constraint: positive, source: "MODEL.md §6, §11 (stiffness in beta of k_bi; reference: 3)"}
  bind_cutoff_U: {value: 4.0, unit: "1", group: motors, constraint: positive, source: "MODEL.md §6 (|U| > 4 skipped)"}
  kPi:    {value: 250.0, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6; Table 2"}
  kPi_Pi_scale: {value: .inf, unit: mM, group: motors, constraint: positive_or_inf, source: "MODEL.md §11 (kPi exp(-[Pi]/scale); inf: constant kPi; reference: 2.555)"}
  Pi:     {value: 0.0, unit: mM, group: motors, constraint: nonnegative, source: "MODEL.md §6 (low Pi: k-Pi = 0; reference: 0.005; elevated-Pi study: 20)"}
  kmax_Pi: {value: 1000.0, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6 (authors' value)"}
  cM_Pi:  {value: 1.9, unit: mM, group: motors, constraint: positive, source: "MODEL.md §6 (authors' value)"}
  ks0:    {value: 1700.0, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6; Table 2"}
  fa:     {value: 5.0, unit: pN, group: motors, constraint: positive, source: "MODEL.md §6; Table 2"}
  Ls:     {value: 6.0, unit: nm, group: motors, constraint: positive, source: "MODEL.md §6; Table 2"}
  kADP:   {value: 300.0, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6; Table 2"}
  # catch-slip rupture laws (MODEL.md §6), f in pN
  b1_f_switch: {value: 5.0, unit: pN, group: motors, constraint: any, source: "MODEL.md §6 (k_break1 branch point)"}
  b1_catch_a:  {value: 166.0, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6"}
  b1_catch_f:  {value: 3.0, unit: pN, group: motors, constraint: positive, source: "MODEL.md §6"}
  b1_slip_lo_a: {value: 3.32, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6 (f <= 5)"}
  b1_slip_lo_f: {value: 1.2, unit: pN, group: motors, constraint: positive, source: "MODEL.md §6 (f <= 5)"}
  b1_hi_c:     {value: 178.45, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6 (f > 5)"}
  b1_slip_hi_a: {value: 12.45, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6 (f > 5)"}
  b1_slip_hi_f: {value: 5.0, unit: pN, group: motors, constraint: positive, source: "MODEL.md §6 (f > 5)"}
  b2_catch_a:  {value: 199.0, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6"}
  b2_catch_f:  {value: 1.5, unit: pN, group: motors, constraint: positive, source: "MODEL.md §6"}
  b2_slip_a:   {value: 8.3, unit: 1/s, group: motors, constraint: nonnegative, source: "MODEL.md §6"}
  b2_slip_f:   {value: 5.0, unit: pN, group: motors, constraint: positive, source: "MODEL.md §6"}
  # reference-only model differences (MODEL.md §11); off in `paper`
  madppi_srx_factor: {value: 0.0, unit: "1", group: motors, constraint: nonnegative, source: "MODEL.md §11 (M.ADP.Pi -> SRX at factor*k10*exp(-F/T01); reference: 0.01)"}
  full_stroke_pi_rupture_only: {value: false, unit: "1", group: motors, constraint: any, source: "MODEL.md §11 (AM*ADP.Pi at d = Ls: reference ruptures only, to M.ATP)"}
  # switches of the motor feedbacks (on in both sets; the twitch study's overlays turn them off)
  thick_feedback: {value: true, unit: "1", group: motors, constraint: any, source: "MODEL.md §6 (SRX rates see F_thick; off: F_thick = 0 in them)"}
  # --- 7. Stochastic simulation ----------------------------------------------
  ru_feedback: {value: true, unit: "1", group: simulation, constraint: any, source: "MODEL.md §4 (A follows the attached motors; off: A held at its starting value)"}
  guard_n:      {value: 3, unit: "1", group: simulation, constraint: nonnegative, source: "MODEL.md §7 (guard while fewer than 3 attached)"}
  guard_factor: {value: 10.0, unit: "1", group: simulation, constraint: positive, source: "MODEL.md §7"}
  slip_distance: {value: 1550.0, unit: nm, group: simulation, constraint: positive, source: "MODEL.md §7"}
  early_slip_retry: {value: false, unit: "1", group: simulation, constraint: any, source: "MODEL.md §7, §11 (reference: on)"}
  early_slip_time: {value: 0.1, unit: s, group: simulation, constraint: nonnegative, source: "MODEL.md §7"}
  early_slip_max_retries: {value: 20, unit: "1", group: simulation, constraint: nonnegative, source: "MODEL.md §7"}
  record_dt:   {value: 0.001, unit: s, group: simulation, constraint: positive, source: "project choice: fixed recording grid of the engine (1 ms)"}
  ode_sync_every_event: {value: true, unit: "1", group: simulation, constraint: any, source: "MODEL.md §7 (at every update the ODE is advanced to the event time; false: only at binding/detachment, R_active then frozen over each excitation grid step)"}
  # --- 8. Protocols ----------------------------------------------------------
  t_pre:        {value: 0.5, unit: s, group: protocol, constraint: nonnegative, source: "MODEL.md §8"}
  twitch_after: {value: 0.4, unit: s, group: protocol, constraint: positive, source: "MODEL.md §8"}
  tetanus_frequency: {value: 200.0, unit: Hz, group: protocol, constraint: positive, source: "MODEL.md §8"}
  tetanus_duration: {value: 0.15, unit: s, group: protocol, constraint: positive, source: "MODEL.md §8"}
  tetanus_after: {value: 0.3, unit: s, group: protocol, constraint: positive, source: "MODEL.md §8"}
  activation_duration: {value: 0.5, unit: s, group: protocol, constraint: positive, source: "MODEL.md §8"}
  loading_duration: {value: 0.5, unit: s, group: protocol, constraint: positive, source: "MODEL.md §8"}
  isometric_duration: {value: 0.5, unit: s, group: protocol, constraint: positive, source: "MODEL.md §8"}
  isometric_average: {value: 0.3, unit: s, group: protocol, constraint: positive, source: "MODEL.md §8 (mean over the last 0.3 s)"}
  load_rate:    {value: 5000.0, unit: pN/s, group: protocol, constraint: positive, source: "MODEL.md §8"}
  # --- 9. Observables --------------------------------------------------------
  window_offset: {value: 0.05, unit: s, group: observables, constraint: nonnegative, source: "MODEL.md §9 (analysis window starts t_ramp + 0.05 s)"}
  T0_ref:   {value: 250.0, unit: pN, group: observables, constraint: positive, source: "MODEL.md §9"}
  V_ref:    {value: 1000.0, unit: nm/s, group: observables, constraint: positive, source: "MODEL.md §9 (L_T / s)"}
  p0:       {value: 83.0, unit: pN*nm, group: observables, constraint: positive, source: "MODEL.md §9; Table 2"}
# Relations between parameters, checked after every resolution (each is a
# comparison over parameter names; `why` is the message when it fails).
relations:
  - rule: "h_ap <= h_max"
    why: "the fine excitation step h_ap cannot be coarser than the normal step h_max (MODEL.md §7)"
  - rule: "h_max * ap_decay_rate <= 1"
    why: "the excitation step h_max must resolve the action-potential decay, 1/ap_decay_rate (MODEL.md §1, §7)"
  - rule: "h_ap * ap_rise_rate <= 1"
    why: "the fine step h_ap must resolve the action-potential rise, 1/ap_rise_rate (MODEL.md §1, §7)"
