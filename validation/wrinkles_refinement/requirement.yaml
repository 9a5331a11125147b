requirement: >-
  For a drop scene and an annulus scene whose parameters are listed in no issue or other
  validation case, the preferred wrinkle number N* (lowest wrinkling energy over sector
  wavenumbers, parabola vertex in ln m) found on two meshes whose resolution differs by a
  factor 1.4 agrees to within one wrinkle.
source: >-
  issue 5 acceptance (unlisted drop and annulus scenes wrinkle with a wrinkle number that is
  stable under mesh refinement, +-1); design.md Wrinkles.
check: fvkfem.validation.checks_wrinkles:check_wrinkles_refinement
quick: false
params:
  refinements: [1.0, 1.4]
  tolerance: 1.0
  scenes:
    drop_g2e-3_t0.07_th75:
      kind: drop
      gamma_tilde: 2.0e-3
      tau_bar: 0.07
      theta_deg: 75.0
      R_out: 8.0
      eps_inv: 1.0e+3
      m0: 18
    annulus_T3_Rout4:
      kind: annulus
      t_in: 1.0e-3
      tau: 3.0
      R_out: 4.0
      eps_inv: 1.0e+3
      m0: 5
