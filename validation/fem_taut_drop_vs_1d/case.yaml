# Validation case fem_taut_drop_vs_1d: a water drop (theta = 60 deg, so the in-plane line
# force gamma cos(theta) makes the dry side tauter: T_O - T_I = gamma cos theta) on a
# load-controlled sheet at tau_bar_inf ~ 1.1 (> 0.2297: taut, unwrinkled, axisymmetric).
#   Y = E t = 72.6 N/m, gamma/Y = 9.9e-4, T* = 0.722 N/m
#   bendability eps^-1 = gamma R^2 / B = 108 (l_bc = R / 10.4)
# The validation runs it in 2D (this file, refinement overridden) and with
# model.axisymmetric: true (the 1D full FvK reference).
name: fem_taut_drop_vs_1d
sheet:
  radius: 5.0e-3
  thickness: 1.0e-5
  young_modulus: 7.26e6
  poisson_ratio: 0.3
drops:
  - radius: 1.0e-3
    center: [0.0, 0.0]
    surface_tension: 0.072
    contact_angle: 60.0
boundary:
  outer: {type: load, tension: 0.72}
  slope: free
discretization:
  element: morley
  refinement: 1.0
  sector: none
model:
  axisymmetric: false
  stability: false
output:
  fields: false
  pictures: false
