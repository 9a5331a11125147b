# several_drops -- three drops of different sizes, liquids and contact angles on one
# clamped film under a taut pre-tension (T_pre = T*, tau_bar ~ 1: unwrinkled, the
# perturbative side of the crossover): no axial symmetry, so only the 2D solver applies
# (model.axisymmetric and sectors are rejected). Shows the superposed, anisotropic stress
# fields of the drops. (Wrinkled multi-drop scenes -- tau_bar ~ 0.1 -- need the full
# disc at ~1e6 DOFs and are not a quick case yet.)
#
# Derived numbers (the scene's scales use the first drop):
#   Y = 72.6 N/m, T* = 0.722 N/m, gamma/Y = 9.9e-4
#   drop 0 (water, R = 1 mm, 90 deg):     tau_bar_inf = 0.997, epsilon^-1 = 995
#   drop 1 (water, R = 0.8 mm, 60 deg):   tau_bar_inf = 1.10,  epsilon^-1 = 637
#   drop 2 (glycerol, R = 0.6 mm, 110 deg, gamma = 0.063 N/m):
#                                         tau_bar_inf = 1.14,  epsilon^-1 = 313
#   gaps between contact lines: 4.2 mm (0-1), 3.4 mm (0-2), 3.6 mm (1-2), all >> ell_bc
name: several_drops
sheet:
  radius: 1.0e-2
  thickness: 3.3e-6
  young_modulus: 2.2e7
  poisson_ratio: 0.3
drops:
  - radius: 1.0e-3
    center: [-3.0e-3, 0.0]
    surface_tension: 0.072
    contact_angle: 90.0
  - radius: 0.8e-3
    center: [3.0e-3, 0.0]
    surface_tension: 0.072
    contact_angle: 60.0
  - radius: 0.6e-3
    center: [0.0, 4.0e-3]
    surface_tension: 0.063
    contact_angle: 110.0
boundary:
  outer: {type: clamped, pretension: 0.72}
  slope: free
discretization:
  element: morley
  refinement: 1.0
  sector: none
