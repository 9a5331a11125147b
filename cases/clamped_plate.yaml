# clamped_plate -- the classical linear check: a clamped, held aluminium plate (no drop)
# under a small uniform pressure. "Held" = outer edge clamped with zero pre-tension
# (boundary.outer {type: clamped, pretension: 0}: u = 0 and w = 0 at the edge) and
# slope clamped (dw/dn = 0). The load is small enough that membrane stretching is
# negligible: w(0) = q a^4 / (64 D) to ~1e-4 relative.
#
# Derived numbers:
#   D = B = E t^3 / (12 (1 - nu^2)) = 6.41 N m
#   q a^4 / (E t^4) = 0.1   (linear regime)
#   w(0) = q a^4 / (64 D) = 1.706e-5 m = 0.017 t (pushed toward -z: w(0) = -1.706e-5 m)
#   nonlinear correction ~ (2.6/5.33) (w0/t)^2 = 1.4e-4 relative
name: clamped_plate
sheet:
  radius: 0.1                # a [m]
  thickness: 1.0e-3          # t [m]
  young_modulus: 7.0e10      # E [Pa] (aluminium)
  poisson_ratio: 0.3
boundary:
  outer: {type: clamped, pretension: 0.0}
  slope: clamped
loads:
  pressure: 70.0             # q [Pa]
discretization:
  element: morley
  refinement: 1.0
  sector: none
model:
  axisymmetric: false
  stability: false
