requirement: >-
  For the Lame annulus pulled at T_in/T_out = 5 with R_out = 8 R_in, the wrinkled extent of
  the preferred sector state is within 5 % of the finite-R_out tension-field value
  L = R_out tau R_in / (R_out + sqrt(R_out^2 - tau^2 R_in^2)) at the highest bendability
  run, and the angle-averaged hoop stress in the wrinkled zone falls with eps^-1.
source: >-
  design.md Reference theory (Lame annulus, tension-field extent with finite R_out);
  issue 5 acceptance (annulus extent within 5 % of the tension-field value); issue 7 item 5
  (reach eps^-1 = 1e5 for the annulus on sectors).
check: fvkfem.validation.checks_wrinkles:check_wrinkles_annulus_tft
quick: false
params:
  t_in: 1.0e-3
  tau: 5.0
  R_out: 8.0
  bendabilities: [1.0e+3, 1.0e+4]   # 1e5 on a sector: see validation/benchmarks/pipeline_reach*.md
  bendabilities_quick: [1.0e+3, 1.0e+4]
  m0_prefactor: 3.0
  # the preferred m is bracketed at the first bendability; the others run m ~ eps^-1/4 from it
  refinement: 1.0
  extent_tolerance: 0.05
