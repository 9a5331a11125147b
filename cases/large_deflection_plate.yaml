# large_deflection_plate -- the same clamped, held plate as clamped_plate.yaml under a
# 1000x larger pressure: q a^4 / (E t^4) = 100, well into the large-deflection regime
# where membrane stretching carries most of the load (w0 ~ 3 t).
# Roark 11.11 (clamped and held), q a^4/(E t^4) = 5.33/(1-nu^2) (w0/t)
# + 2.6/(1-nu^2) (w0/t)^3, gives w0/t ~ 3.06 but overestimates w0 by ~5-8 % here:
# the reference is the 1D axisymmetric FvK solver (model.axisymmetric: true), not the
# formula. Linear theory would give w0/t = 17.1. Slopes stay small (~ 1.5 w0/a = 0.05).
#
# Derived numbers:
#   D = 6.41 N m, q = 7.0e4 Pa, q a^4 / (E t^4) = 100
name: large_deflection_plate
sheet:
  radius: 0.1
  thickness: 1.0e-3
  young_modulus: 7.0e10
  poisson_ratio: 0.3
boundary:
  outer: {type: clamped, pretension: 0.0}
  slope: clamped
loads:
  pressure: 7.0e4            # q [Pa]
discretization:
  element: morley
  refinement: 1.0
  sector: none
continuation:                # Newton from a flat plate diverges at full load: ramp it
  parameter: pressure
  start: 0.0
  initial_steps: 10
model:
  axisymmetric: false
  stability: false
