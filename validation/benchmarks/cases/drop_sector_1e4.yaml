# Reach benchmark (issue 7): a centred drop (gamma/Y = 1e-3, tau_bar_inf = 0.1, R_out = 8 R)
# continued in bendability from eps^-1 = 1e2 to 1e4 on a cyclic sector of 9 deg (m = 40,
# near the preferred wrinkle number there; see validation/wrinkles_drop_sectors).
# Run by `fvkfem bench --pipeline validation/benchmarks/cases/*.yaml`.
name: drop_sector_1e4
sheet:
  radius: 0.008
  inner_radius: null
  thickness: 1.0449880382090505e-06
  young_modulus: 69474479.46334895
  poisson_ratio: 0.3
drops:
- radius: 0.001
  center:
  - 0.0
  - 0.0
  surface_tension: 0.0726
  contact_angle: 90.0
boundary:
  outer:
    type: clamped
    pretension: 0.0726
  slope: free
loads:
  pressure: 0.0
discretization:
  element: morley
  refinement: 1.0
  sector: 9.0
model:
  axisymmetric: false
  stability: true
output:
  fields: false
  pictures: false
continuation:
  parameter: bendability
  start: 100.0
