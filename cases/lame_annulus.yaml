# lame_annulus -- the Lame problem: an annulus without drops, pulled at both edges,
# T_in = 5 T_out. Above the onset ratio tau_c = 2 R_out^2 / (R_in^2 + R_out^2) the
# membrane solution has hoop compression and radial wrinkles form near the hole.
#
# Derived numbers:
#   tau = T_in / T_out = 5.0 > tau_c = 2 * 64 / 65 = 1.969   (wrinkled)
#   TFT wrinkled zone: R_in < r < L with T_in R_in (R_out^2 + L^2) = 2 T_out L R_out^2:
#     L = 2.81 mm (infinite sheet: tau R_in / 2 = 2.5 mm), sigma_rr = T_in R_in / r there
#   bendability epsilon^-1 = T_in R_in^2 / B = 690;  (B/T_in)^(1/2) = 38 um = R_in/26
#   strains: T_in / (E t) = 6.9e-4
name: lame_annulus
sheet:
  radius: 8.0e-3             # R_out [m]
  inner_radius: 1.0e-3       # R_in [m]
  thickness: 3.3e-6
  young_modulus: 2.2e7
  poisson_ratio: 0.3
drops: []
boundary:
  outer: {type: load, tension: 1.0e-2}   # T_out [N/m]
  inner: {type: load, tension: 5.0e-2}   # T_in [N/m]
  slope: free
loads:
  pressure: 0.0
discretization:
  element: morley
  refinement: 1.0
  sector: none
model:
  stability: true
