requirement: >-
  For a centred drop below the membrane onset (tau_bar_inf = 0.1 < 0.2297, gamma/Y = 1e-3),
  the wrinkled states computed on cyclic sectors approach tension-field theory as the
  bendability grows (the angle-averaged hoop stress in the TFT wrinkled zone is less
  compressive than the axisymmetric state's and falls with eps^-1), and the preferred
  wrinkle number (lowest wrinkling energy over sector wavenumbers) grows over the two
  decades eps^-1 = 1e3..1e5 with a fitted log-log exponent within [0.15, 0.35] of the
  predicted 1/4.
source: >-
  Paper (seed 000) sections 3-4 (tension-field theory of the drop, leading-order T_I,
  L_I, L_O); design.md Wrinkles (N ~ (R/l_bc)^(1/2) = eps^(-1/4)); issue 5 item 5 and
  issue 7 acceptance (N(eps^-1) over two decades from sectors, TFT errors).
check: fvkfem.validation.checks_wrinkles:check_wrinkles_drop_sectors
quick: false
params:
  gamma_tilde: 1.0e-3
  tau_bar: 0.1
  bendabilities: [1.0e+3, 3.0e+3, 1.0e+4, 3.0e+4, 1.0e+5]
  # points at eps^-1 >= path_from_min are reached by continuation in bendability on each
  # sector from path_from (below the onset); a single solve there descends slowly
  path_from: 5.0e+2
  path_from_min: 2.0e+4
  bendabilities_quick: [1.0e+3, 1.0e+4]
  m0_prefactor: 3.5
  refinement: 1.0
  refinement_quick: 1.0
  exponent_window: [0.15, 0.35]
