# quickstart -- the default wrinkled drop: a water drop on a pre-tensioned, clamped soft
# polymer film. Non-perturbative regime: the drop-induced tension near the contact line
# is ~4x the far-field tension and the hoop stress turns compressive -> radial wrinkles.
#
# Derived numbers (SI; check with `fvkfem schema --check cases/quickstart.yaml`):
#   Y = E t = 72.6 N/m,  B = E t^3 / (12 (1 - nu^2)) = 7.24e-11 N m
#   gamma/Y = 9.9e-4                      (nearly inextensible, << 1)
#   T* = gamma^(2/3) Y^(1/3) = 0.722 N/m  (elasto-capillary tension scale)
#   T_pre / (gamma^2 Y sin^2 theta)^(1/3) = 0.0997, but clamped at R_out = 8 R the far
#   field relaxes to T_inf = 0.0792 N/m, i.e. tau_bar_inf = 0.1097 (< 0.2297: wrinkled;
#   the clamped-edge relation of the paper, section 4.2.1; `theory.leading_order` of the
#   summary)
#   bendability epsilon^-1 = gamma R^2 / B = 995;  ell_bc = (B/gamma)^(1/2) = 32 um = R/32
#   t/ell_bc = (12 (1 - nu^2) gamma/Y)^(1/2) = 0.104: the shear correction to thin-plate
#   bending in that layer is of order (t/ell_bc)^2 ~ 1 % (the run warns above 3 %)
#   leading-order TFT at that far field (the run's `theory.leading_order`): T_I = 0.281
#   N/m = 3.9 T_pre; wrinkled zone L_I = 0.905 mm .. L_O = 1.771 mm, well inside
#   R_out = 8 R; contact-line slope phi = 0.257 rad
#   expected wrinkle number: m_c = 23 at the onset (1D Fourier stability of the
#   axisymmetric state, the run's `theory.fourier_stability`)
# Continuation in bendability over two decades, from epsilon^-1 = 10 (a 100x stiffer sheet)
# to the physical value: the axisymmetric branch is followed with the inertia of every
# tangent checked; the first unstable step is rejected and halved until the onset is
# bracketed to 0.02 decades, the branch is switched along the critical mode, and the
# wrinkled branch is followed to the physical value.
# sector: auto runs one wavelength of the critical mode of the axisymmetric state (1D
# Fourier stability: m_c = 23 here) on a cyclic sector, ~25k DOFs instead of 1.3e5 for the
# full disc (sector: none, meshed in the wrinkled zone only; validation/benchmarks/full_disc.md); the wrinkle number is then fixed to m_c (the summary says so). Measured
# (fvkfem bench --pipeline cases/quickstart.yaml, validation/benchmarks/pipeline_quickstart.md):
# N = 23, amplitude extent L_I = 0.917 mm .. L_O = 1.846 mm, stress extent (Lame fit)
# L_O = 1.618 mm (TFT: 0.905, 1.771 mm).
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
