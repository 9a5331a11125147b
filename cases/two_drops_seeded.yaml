# two_drops_seeded -- the two_drops scene (two equal water drops 4 R apart on a clamped,
# pre-tensioned film; see cases/two_drops.yaml for the derived numbers) at its own
# bendability epsilon^-1 = 995, without a path: the run solves the scene's 2D tension
# field, builds a mesh designed from it, seeds that state with wrinkles of
# N = round(1.1 N_CM) about each drop (amplitude from the tension field's slack strain)
# and relaxes it by energy descent to a stable state (model.initial_state:
# tension_field). Its wrinkle number is one of the stable ones at 995, set by the seed;
# cases/two_drops.yaml follows the path from epsilon^-1 = 100 and reports the one its
# onset and mode changes produced.
# Measured (2026-12-18, package of 88896fb, 2 threads, the machine idle but for ~1 min of tests;
# validation/benchmarks/pipeline_drops.md): 208,215 DOFs, 10:19 wall, peak RSS 2.87 GB;
# seeded N = 20, 20 (N_CM = 18.1, 18.0), 114 descent iterations to a stable state with
# N = 18, 19; per drop T_I -2.0 / -2.2 % against the tension field. The path of
# cases/two_drops.yaml took 84 min to reach 995 and ended at N = 18, 18 with the same
# errors against the tension field to a few 1e-3.
name: two_drops_seeded
sheet:
  radius: 8.0e-3            # R_out [m]
  inner_radius: null
  thickness: 3.3e-6         # t [m]
  young_modulus: 2.2e7      # E [Pa]
  poisson_ratio: 0.3
drops:
  - radius: 1.0e-3          # R [m]
    center: [-2.0e-3, 0.0]
    surface_tension: 0.072  # water [N/m]
    contact_angle: 90.0     # [deg]
  - radius: 1.0e-3
    center: [2.0e-3, 0.0]
    surface_tension: 0.072
    contact_angle: 90.0
boundary:
  outer: {type: clamped, pretension: 0.0506}   # T_pre [N/m]
  slope: free
loads:
  pressure: 0.0
discretization:
  element: morley
  refinement: 1.0
  sector: none
model:
  axisymmetric: false
  stability: true
  initial_state: tension_field   # one state at eps^-1 = 995, no path (fvkfem.workflow.seed)
output:
  fields: true
  pictures: true
