# taut_drop -- the same drop and film as quickstart.yaml, but under a ten times larger,
# load-controlled edge tension: tau_bar_inf ~ 1, the perturbative side of the crossover.
# The membrane solution is unwrinkled (tau_bar_inf > 0.2297): the state stays
# axisymmetric and stable, T_I is only ~1.05x T_edge, and the 2D result must agree with
# the 1D axisymmetric FvK reference (set model.axisymmetric: true to run that one).
#
# Derived numbers:
#   Y = 72.6 N/m, gamma/Y = 9.9e-4, T* = 0.722 N/m
#   tau_bar_inf = T_edge / (gamma^2 Y sin^2 theta)^(1/3) = 0.997
#   epsilon^-1 = gamma R^2 / B = 995, ell_bc = 32 um
#   leading order (`fvkfem theory --tau-bar 0.997`): T_I = 1.052 (gamma^2 Y)^(1/3)
#   = 0.76 N/m, unwrinkled; contact-line slope phi = 0.95 (gamma/Y)^(1/3) = 0.095 rad
name: taut_drop
sheet:
  radius: 8.0e-3
  thickness: 3.3e-6
  young_modulus: 2.2e7
  poisson_ratio: 0.3
drops:
  - radius: 1.0e-3
    center: [0.0, 0.0]
    surface_tension: 0.072
    contact_angle: 90.0
boundary:
  outer: {type: load, tension: 0.72}   # T_edge [N/m]
  slope: free
discretization:
  element: morley
  refinement: 1.0
  sector: none
model:
  axisymmetric: false
  stability: true
