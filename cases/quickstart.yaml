# quickstart -- the default wrinkled drop: a water drop on a pre-tensioned, clamped soft
# polymer film. Non-perturbative regime: the drop-induced tension near the contact line
# is ~4x the far-field tension and the hoop stress turns compressive -> radial wrinkles.
#
# Derived numbers (SI; check with `fvkfem schema --check cases/quickstart.yaml`):
#   Y = E t = 72.6 N/m,  B = E t^3 / (12 (1 - nu^2)) = 7.24e-11 N m
#   gamma/Y = 9.9e-4                      (nearly inextensible, << 1)
#   T* = gamma^(2/3) Y^(1/3) = 0.722 N/m  (elasto-capillary tension scale)
#   tau_bar_inf = T_pre / (gamma^2 Y sin^2 theta)^(1/3) = 0.0997   (< 0.2297: wrinkled)
#   bendability epsilon^-1 = gamma R^2 / B = 995;  ell_bc = (B/gamma)^(1/2) = 32 um = R/32
#   leading-order TFT (`fvkfem theory --tau-bar 0.0997`): T_I = 0.382 (gamma^2 Y)^(1/3)
#   = 0.276 N/m = 3.8 T_pre; wrinkled zone L_I = 0.90 R .. L_O = 1.92 R, well inside
#   R_out = 8 R; contact-line slope phi = 2.62 (gamma/Y)^(1/3) = 0.26 rad
#   expected wrinkle number ~ 40 (design estimate at epsilon^-1 = 1e3; m ~ eps^(-1/4))
# Continuation in bendability over two decades, from epsilon^-1 = 10 (a 100x stiffer sheet)
# to the physical value: the axisymmetric branch is followed with the inertia of every
# tangent checked; the first unstable step is rejected and halved until the onset is
# bracketed to 0.02 decades, the branch is switched along the critical mode, and the
# wrinkled branch is followed to the physical value.
# sector: auto runs one wavelength of the critical mode of the axisymmetric state (1D
# Fourier stability: m_c = 23 here) on a cyclic sector, ~25k DOFs instead of ~6e5 for the
# full disc; the wrinkle number is then fixed to m_c (the summary says so). Measured: 82 s
# on 2 cores, N = 23, L_I = 0.92 mm, L_O = 1.85 mm (TFT: 0.90, 1.92 mm).
name: quickstart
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
  sector: auto              # one wavelength of the critical mode (1D Fourier stability): cheap, m fixed to m_c
continuation:
  parameter: bendability
  start: 1.0e1
model:
  axisymmetric: false
  stability: true
output:
  fields: true
  pictures: true
