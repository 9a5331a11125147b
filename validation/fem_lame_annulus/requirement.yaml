requirement: >-
  The membrane stresses of a flat annulus pulled at both edges below the wrinkling
  threshold (T_in/T_out = 1.2 < tau_c = 1.8) converge to the Lame closed form in relative
  L2 norm with fitted rate h^p, p in [1.7, 2.3], error <= 1e-4 at the finest level
  (quick: 5e-4), while w stays 0, sigma_tt > 0 and the rigid-mode pins carry no load.
source: >-
  Lame solution sigma_rr = A + B/r^2, sigma_tt = A - B/r^2 (Timoshenko & Goodier, Theory
  of Elasticity, thick-walled cylinder); fvkfem.theory.closed_forms.lame_annulus; as
  tests/fem/test_lame.py on gmsh annuli
check: fvkfem.validation.checks_fem:check_lame_annulus
quick: true
params:
  R_in: 1.0
  R_out: 3.0
  T_in: 1.2e-2
  T_out: 1.0e-2
  h: [0.4, 0.2, 0.1, 0.05]
  h_quick: [0.4, 0.2, 0.1]
  rate_window: [1.7, 2.3]
  bound: 1.0e-4
  bound_quick: 5.0e-4
