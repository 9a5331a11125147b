requirement: >-
  The universal constants computed from the leading-order solution agree with the paper's
  typed values, k = 0.012, tau_c = 0.2297 and C = -4.394, to half a unit of the last printed
  digit, and satisfy tau_c = k^(1/3), T_c = 2 tau_c and C = 1/(8k) + (10/3) ln k.
source: >-
  Paper (seed 000) App. A.2.1-A.2.2, eq. FTking (k), onset of hoop compression (tau_c),
  eq. PhiAnalytical (C); series Psi_1 = x - x^3/16 - x^5/384 (closed form)
check: fvkfem.validation.checks_theory:check_theory_constants
quick: true
params:
  tolerances: {k: 5.0e-4, tau_c: 5.0e-5, C: 5.0e-4}
