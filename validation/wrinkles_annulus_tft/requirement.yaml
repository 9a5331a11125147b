requirement: >-
  For the Lame annulus pulled at T_in/T_out = 5 with R_out = 8 R_in, the wrinkled extent of
  the sector state (read from the stresses: the hoop-stress zero of the Lame field fitted
  to the taut outer half, fvkfem.analysis.tension_field) is within 5 % of the finite-R_out
  tension-field value L = R_out tau R_in / (R_out + sqrt(R_out^2 - tau^2 R_in^2)) at the
  highest bendability run, its error falls with eps^-1, and the angle-averaged hoop stress
  in the wrinkled zone falls with eps^-1. The hoop-stress crossing and the amplitude
  extent (A_N >= 0.1 max) are reported beside it.
source: >-
  design.md Reference theory (Lame annulus, tension-field extent with finite R_out);
  issue 5 acceptance (annulus extent within 5 % of the tension-field value); issue 7 item 5
  (the annulus at eps^-1 = 1e5 on a sector: validation/benchmarks/pipeline_reach_annulus.md).
check: fvkfem.validation.checks_wrinkles:check_wrinkles_annulus_tft
quick: false
params:
  t_in: 1.0e-3
  tau: 5.0
  R_out: 8.0
  bendabilities: [1.0e+3, 1.0e+4]
  # 1e5 on a sector: validation/benchmarks/pipeline_reach_annulus.md (m = 22, continued
  # from 1e3). A scan point there can be continued on its sector: path_from /
  # path_from_min (as in wrinkles_drop_sectors)
  bendabilities_quick: [1.0e+3, 1.0e+4]
  m0_prefactor: 3.0
  # the preferred m is bracketed at the first bendability; the others run m ~ eps^-1/4 from it
  refinement: 1.0
  extent_tolerance: 0.05
