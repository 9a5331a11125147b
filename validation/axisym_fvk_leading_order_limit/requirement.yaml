requirement: >-
  The 1D full FvK solution with bending tends to the leading-order membrane theory as
  gamma/Y -> 0, the deviation of T_I and phi decaying like (gamma/Y)^(1/3) (fitted exponent
  within 0.05 of 1/3).
source: >-
  Paper (seed 000) App. A.2.1 (leading order) and §3 (corrections O((gamma/Y)^(1/3)) from
  the jump T_O - T_I = gamma cos theta); design.md reference theory items 1 and 4
check: fvkfem.validation.checks_theory:check_axisym_leading_order_limit
quick: true
params:
  bendability: 1.0e+6
  exponent_tol: 0.05
