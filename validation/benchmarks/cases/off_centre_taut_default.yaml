# The taut drop of issue 15 (gamma/Y = 1.1e-4, theta = 120 deg, eps^-1 = 3.2e3, tau_bar_inf = 2.95,
# R_out = 8 R, load-controlled edge) moved off the centre to (2 R, 0): no axial symmetry.
# Built by a script from those numbers: Y = gamma/1.1e-4, B = gamma R^2/3.2e3, T_edge = 2.95 T*.
name: off_centre_taut_default
sheet:
  radius: 0.008
  thickness: 6.126785454053373e-07
  young_modulus: 1068334217.7624626
  poisson_ratio: 0.3
drops:
- radius: 0.001
  center:
  - 0.002
  - 0.0
  surface_tension: 0.072
  contact_angle: 120.0
boundary:
  outer:
    type: load
    tension: 4.027578728554001
  slope: free
discretization:
  element: morley
  refinement: 1.0
  sector: none
model:
  axisymmetric: false
  stability: true
output:
  fields: false
  pictures: false
