requirement: >-
  For two equal drops 4 R apart on a clamped sheet (wrinkled zones overlapping), full-sheet
  FvK wrinkled states at eps^-1 = 3e2, 1e3 and 3e3 approach the scene's 2D tension-field
  solution: per drop, the mean hoop stress over the tension field's wrinkled zone and the
  mean relative error of its inner and outer boundaries fall like eps^p with fitted p in
  [0.2, 1.0], and at eps^-1 = 3e3 the hoop stress is below 0.05 S and both boundaries
  within 10 %. The outer boundary is read from the taut field beyond the zone (the
  per-window hoop-stress zero of a Lame-type fit, as the annulus and centred-drop cases
  read it), in the windows where that reading gives the tension field's own edge within
  3 % (at least 3 per drop); the hoop-stress crossing is reported beside it.
source: >-
  Tension-field theory as the eps -> 0 limit of FvK (Pipkin; Steigmann; design.md "Tension-
  field membrane"), computed for this scene by the package's 2D tension-field solver
  (validated separately: tft_centred_drop, tft_lame_annulus, tft_convergence); the paper
  section 4.2.2 for the scene (interacting drops); expected rate 1/2 from the residual
  compression sigma_tt ~ B N^2 / r^2 with N ~ eps^-1/4 (design.md), as the Lame annulus
  shows (wrinkles_annulus_tft). Until the run of b691546 (FAIL, p = 0.17) the outer
  boundary was the crossing, which converges at p = 0.15 even on the exact Lame annulus
  (wrinkles_annulus_tft: -0.172, -0.122 at 1e3, 1e4) while the outer-field reading falls
  with p = 0.48 there and 0.34 for the centred drop (wrinkles_drop_sectors); window and
  bounds unchanged (validation/benchmarks/drops_two_tft.md).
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
    L_O_outer_field_mean_abs: 0.10
    L_I_stress_mean_abs: 0.10
