requirement: >-
  The closed-form approximant of phi/(gamma sin theta/Y)^(1/3) versus tau_bar is within 3 %
  of the exact leading-order curve 1/T_I_bar over tau_bar in [1e-3, 1e3] with the computed
  (smoothly joined, minimax) constants; the paper's typed constants reproduce their measured
  3.10 % maximum error.
source: >-
  Paper (seed 000) eq. PhiAnalytical (A1 = 0.839, A2 = 0.351, A3 = 1.069, "within 3 %");
  exact curve from App. A.2.1-A.2.2
check: fvkfem.validation.checks_theory:check_theory_approximant
quick: true
params:
  tau_range: [1.0e-3, 1.0e+3]
  paper_error_window: [0.0305, 0.0311]
  fitted_bound: 0.03
