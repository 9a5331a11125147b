requirement: >-
  A centred drop on a sheet pre-tensioned above the membrane onset (tau_bar_inf = 0.3 and
  1.0 > 0.2297, gamma/Y = 1e-3) stays axisymmetric and stable at eps^-1 = 1e2 and 1e3:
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
  bendabilities: [1.0e+2, 1.0e+3]   # 1e4 needs ~8e5 DOFs on the full disc (measured)
  bendabilities_quick: [1.0e+3]
  refinement: 0.5   # taut: no wrinkle ring to resolve; the full disc at 1.0 needs 6.5e5 DOFs at 1e3
