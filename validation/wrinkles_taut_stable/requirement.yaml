requirement: >-
  A centred drop on a sheet pre-tensioned above the membrane onset (tau_bar_inf = 0.3 and
  1.0 > 0.2297, gamma/Y = 1e-3) stays axisymmetric and stable at every bendability run:
  no negative eigenvalue of the 2D tangent on the full disc and none of the per-m 1D
  Fourier problems, no wrinkles in the solution.
source: >-
  Paper (seed 000) App. A.2.1 (no hoop compression for tau_bar_inf > tau_c = 0.2297);
  issue 5 item 5 (tau_bar_inf > 0.2297 stays axisymmetric and stable).
check: fvkfem.validation.checks_wrinkles:check_wrinkles_taut_stable
quick: false
params:
  gamma_tilde: 1.0e-3
  tau_bars: [0.3, 1.0]
  bendabilities: [1.0e+2, 1.0e+3, 1.0e+4]
  bendabilities_quick: [1.0e+3]
  refinement: 1.0
