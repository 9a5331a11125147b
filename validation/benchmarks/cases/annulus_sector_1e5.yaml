# Reach benchmark (issue 7): the Lame annulus (T_in/T_out = 5, R_out = 8 R_in, T_in/Y = 1e-3)
# continued in bendability from eps^-1 = 1e3 to 1e5 on a cyclic sector of 360/22 deg.
# Run by `fvkfem bench --pipeline validation/benchmarks/cases/*.yaml`.
name: annulus_sector_1e5
sheet:
  radius: 0.008
  inner_radius: 0.001
  thickness: 3.304542328371661e-07
  young_modulus: 219697594.35877526
  poisson_ratio: 0.3
drops: []
boundary:
  outer:
    type: load
    tension: 0.01452
  inner:
    type: load
    tension: 0.0726
  slope: free
loads:
  pressure: 0.0
discretization:
  element: morley
  refinement: 1.0
  sector: 16.363636363636363
model:
  axisymmetric: false
  stability: true
output:
  fields: false
  pictures: false
continuation:
  parameter: bendability
  start: 1000.0
