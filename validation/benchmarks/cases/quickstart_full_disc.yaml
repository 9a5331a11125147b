# The quickstart drop (cases/quickstart.yaml) on the full disc, no sector: issue 15 item 5.
# The full disc follows its own path; its mesh is designed from the axisymmetric
# tension-field theory's wrinkled zone (fvkfem.workflow.tft_mesh, fvkfem.workflow.mesh.
# designed_zones), since the 1D state is unstable at eps^-1 = 995 (m_c = 23).
name: quickstart_full_disc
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
  sector: none              # the full disc
continuation:
  parameter: bendability
  start: 1.0e1
model:
  axisymmetric: false
  stability: true
output:
  fields: true
  pictures: true
