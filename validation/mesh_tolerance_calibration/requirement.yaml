requirement: >-
  The default mesh of discretization.tolerance meets it: on taut centred drop scenes that
  the calibration did not use (V4's sweep also set Morley's isotropic constant; gamma/Y 1e-5..1e-2, theta 45..150 deg, eps^-1 500..1e4,
  tau_bar_inf 0.4..10, load or clamped outer edge, free or clamped slope), every element's
  discretisation error of T_I, T_O, w(0) and phi against the 1D full FvK is within the
  tolerance; the constants of the error model (fvkfem.geometry.accuracy.MODELS) are not
  exceeded by their re-fit on the calibration scenes (on the sizes the sizing builds at
  tolerances up to the schema's 1e-2: a level of h0 or h_iso above the contact line's
  window cap there is run and listed, not fitted); error against DOFs and against time
  is shown for every element.
  Morley is verified at 3e-3: its isotropic default mesh at
  1e-3 is 0.3 M to 3.8 M DOFs on these scenes (beyond a 4 GB share of the machine);
  runs whose estimated peak memory exceeds max_memory_gb are skipped and listed. Cost of the full case:
  about 60 runs of 0.05 M to 0.3 M DOFs, ~1.5 h on 2 shared cores (not quick).
source: >-
  Issue 15 items 1, 2, 5; the 1D full FvK with bending (fvkfem.theory.axisym_fvk, design.md
  reference theory item 4) is exact for the axisymmetric branch of a centred taut drop; the
  error model e = sum_f C_f (h_f / l_f)^p_f (fvkfem.geometry.accuracy) with l* = (B/T_I)^(1/2)
  the bending boundary layer at the contact line and R its radius.
check: fvkfem.validation.checks_mesh:check_mesh_tolerance
quick: false
params:
  tolerance: {morley: 3.0e-3, hhj: 1.0e-3, argyris: 1.0e-3}
  calibration_tolerance: {morley: 1.0e-2, hhj: 1.0e-3, argyris: 1.0e-3}
  max_memory_gb: 4.0
  elements: [morley, hhj, argyris]
  calibration_scenes:
    C1_load_free:  {gamma_tilde: 1.0e-3, theta_deg: 90.0, eps_inv: 1.0e+3, tau_bar: 1.0}
    C2_clamped_free: {gamma_tilde: 1.0e-4, theta_deg: 60.0, eps_inv: 1.0e+3, tau_bar: 3.0,
                      outer: clamped}
    C3_clamped_clamped: {gamma_tilde: 1.0e-3, theta_deg: 120.0, eps_inv: 300.0,
                         tau_bar: 0.5, outer: clamped, slope: clamped}
  sweeps:
    hhj: {n_theta: [48, 64, 96], h0: [2.0, 1.0]}
    argyris: {n_theta: [48, 64, 96], h0: [2.0, 1.0]}
    morley: {h_iso: [3.0, 2.0, 1.5]}
  sweeps_quick:
    hhj: {n_theta: [64]}
    morley: {h_iso: [2.0]}
  verification_scenes:
    V1_issue15_taut: {gamma_tilde: 1.1e-4, theta_deg: 120.0, eps_inv: 3.2e+3, tau_bar: 2.95}
    V2_load_clamped: {gamma_tilde: 1.0e-2, theta_deg: 90.0, eps_inv: 1.0e+4, tau_bar: 1.0,
                      slope: clamped}
    V3_near_threshold: {gamma_tilde: 3.0e-4, theta_deg: 45.0, eps_inv: 2.0e+3, tau_bar: 0.4,
                        outer: clamped}
    V4_high_tension: {gamma_tilde: 1.0e-3, theta_deg: 150.0, eps_inv: 500.0, tau_bar: 10.0}
    V5_stiff_clamped: {gamma_tilde: 1.0e-5, theta_deg: 90.0, eps_inv: 1.0e+3, tau_bar: 1.5,
                       outer: clamped, slope: clamped}
  verification_scenes_quick:
    V4_high_tension: {gamma_tilde: 1.0e-3, theta_deg: 150.0, eps_inv: 500.0, tau_bar: 10.0}
  cost_scene:
    C1_load_free:  {gamma_tilde: 1.0e-3, theta_deg: 90.0, eps_inv: 1.0e+3, tau_bar: 1.0}
  cost_tolerances: [1.0e-2, 3.0e-3, 1.0e-3]
  cost_tolerances_quick: [1.0e-2]
