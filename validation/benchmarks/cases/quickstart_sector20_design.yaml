# The quickstart drop on a cyclic sector of 20 deg with the full disc's design sizes
# (h_contact = l*, h_wrinkle = 2 pi r / (23 x 8) at r = L_I): the equal-resolution
# cross-check of the full disc (full_disc.md); run with --allow-coarse (the mesh guard
# resolves N = 39 on sectors).
name: quickstart_sector20_design
sheet:
  radius: 8.0e-3            # R_out [m]
  inner_radius: null
  thickness: 3.3e-6         # t [m]
  young_modulus: 2.2e7      # E [Pa] (22 MPa)
  poisson_ratio: 0.3
drops:
  - radius: 1.0e-3          # R [m]
    center: [0.0, 0.0]
    surface_tension: 0.072  # water [N/m]
    contact_angle: 90.0     # [deg]
boundary:
  outer: {type: clamped, pretension: 0.072}   # T_pre [N/m]
  slope: free
loads:
  pressure: 0.0
discretization:
  element: morley
  refinement: 1.0
  sector: 20.0
  h_contact: 1.606e-5
  h_wrinkle: 3.09e-5
continuation:
  parameter: bendability
  start: 1.0e1
model:
  axisymmetric: false
  stability: true
output:
  fields: true
  pictures: true
