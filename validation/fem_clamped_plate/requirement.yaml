requirement: >-
  The 2D solver's centre deflection of a clamped circular plate under a small uniform
  pressure converges to the closed form w(0) = -q a^4/(64 D) for every deflection element
  (morley, hhj, argyris), with fitted error ~ DOFs^p, p in [-1.2, -0.85] (h^2 on the
  straight-edged disc), and error at the finest level <= 3e-3 (quick: 1e-2).
source: >-
  Timoshenko & Woinowsky-Krieger, Theory of Plates and Shells, 2nd ed. (1959), section 15
  (uniformly loaded circular plate with clamped edge), w(0) = q a^4/(64 D); the same check
  as tests/fem/test_plates.py on gmsh discs
check: fvkfem.validation.checks_fem:check_clamped_plate
quick: true
params:
  h:
    morley: [0.2, 0.1, 0.05, 0.025]
    hhj: [0.2, 0.1, 0.05, 0.035]
    argyris: [0.4, 0.2, 0.1, 0.05]
  h_quick:
    morley: [0.2, 0.1, 0.05]
    hhj: [0.2, 0.1, 0.05]
    argyris: [0.4, 0.2, 0.1]
  rate_window: [-1.2, -0.85]
  bound: 3.0e-3
  bound_quick: 1.0e-2
