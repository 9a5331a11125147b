requirement: >-
  For two equal drops 4 R apart on a clamped sheet (wrinkled zones overlapping), full-sheet
  FvK wrinkled states at eps^-1 = 3e2, 1e3 and 3e3 approach the scene's 2D tension-field
  solution: per drop, the mean hoop stress over the tension field's wrinkled zone and the
  mean relative error of its inner and outer boundaries fall like eps^p with fitted p in
  [0.2, 1.0], and at eps^-1 = 3e3 the hoop stress is below 0.05 S and both boundaries
  within 10 %.
source: >-
  Tension-field theory as the eps -> 0 limit of FvK (Pipkin; Steigmann; design.md "Tension-
  field membrane"), computed for this scene by the package's 2D tension-field solver
  (validated separately: tft_centred_drop, tft_lame_annulus, tft_convergence); the paper
  section 4.2.2 for the scene (interacting drops); expected rate 1/2 from the residual
  compression sigma_tt ~ B N^2 / r^2 with N ~ eps^-1/4 (design.md), as the Lame annulus
  shows (wrinkles_annulus_tft).
check: fvkfem.validation.checks_drops:check_two_drops_tft
quick: false
params:
  # cases/two_drops.yaml with the pretension lowered from 0.0506 to 0.035 N/m, so that the
  # scene already wrinkles at eps^-1 = 3e2 (one such drop centred on this sheet: 1D onset
  # at eps^-1 = 107-111, critical m = 8; `fvkfem stability`)
  scene:
    young_modulus: 2.2e7
    thickness: 3.3e-6
    poisson_ratio: 0.3
    R_out: 8.0e-3
    drop_radius: 1.0e-3
    surface_tension: 0.072
    contact_angle: 90.0
    separation: 4.0e-3
    pretension: 0.035
    continuation_start: 50.0
  bendabilities: [3.0e+2, 1.0e+3, 3.0e+3]
  # each state is the stable one the energy descent reaches from the scene's tension field
  # seeded with wrinkles (model.initial_state: tension_field, fvkfem.workflow.seed), not a
  # bendability path: the paths took 36 min at 3e2 and 3.6 h at 1e3, and the one to 3e3 was
  # never finished (validation/benchmarks/drops_two_tft.md); auto: the paths
  initial_state: tension_field
  refinement: 1.0
  rate_window: [0.2, 1.0]
  bounds:
    hoop_mean_over_S: 0.05
    L_O_stress_mean_abs: 0.10
    L_I_stress_mean_abs: 0.10
