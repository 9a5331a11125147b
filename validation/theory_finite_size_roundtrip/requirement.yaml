requirement: >-
  The finite-size relations invert exactly: phi -> T_inf -> phi, T_inf -> T_pre -> T_inf and
  T_inf -> T_edge -> T_inf round trips agree to 1e-8 for wrinkled and taut states at several
  parameter sets, and the 1D FvK far field of a clamped sheet matches eq. Tedge-2.
source: >-
  Paper (seed 000) §4.2.1, eqs. Tedge-1 (load control), Tedge-2 (clamped after
  pre-tension), Lameaxi and LameFT (dry Lame field)
check: fvkfem.validation.checks_theory:check_finite_size_roundtrip
quick: true
params:
  rel_tol: 1.0e-8
