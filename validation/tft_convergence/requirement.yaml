requirement: >-
  Under mesh refinement (all sizes of tension_field_spec divided by r, h ~ 1/r) the
  errors of T_I, T_O and phi of a centred drop (tau_bar = 0.1, theta = 90 deg) against the
  leading-order TFT fall like h^p with fitted p in [1.5, 3] (P2 fields) over >= 3
  refinements in the asymptotic range (refinement 0.7 to 2.0; at 0.5 the T_I error's
  local rate is 1.39), with the contact-line flux band the same on every level (0.4 R), and
  every quantity (also L_I, L_O) is within 3e-3 on the finest level.
source: >-
  Paper App. A.2.2 via fvkfem.theory.finite_size.predict (exact for this model at
  theta = 90 deg); P2 finite elements: O(h^2) stresses and slopes
check: fvkfem.validation.checks_tension_field:check_tft_convergence
quick: false
params:
  tau_bar: 0.1
  refinements: [0.7, 1.0, 1.4, 2.0]
  refinements_quick: [0.7, 1.0, 1.4]
  rate_window: [1.5, 3.0]
  bound: 3.0e-3
  eta: 1.0e-8
