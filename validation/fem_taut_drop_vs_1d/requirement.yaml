requirement: >-
  For a taut (unwrinkled) drop on a load-controlled sheet, the 2D pipeline's contact-line
  tensions T_I, T_O and centre deflection w(0) agree with the 1D full FvK solution of the
  same case (model.axisymmetric: true) within 0.5 % at every refinement, the w(0)
  difference decreasing as DOFs^p with p in [-1.4, -0.7].
source: >-
  The axisymmetric full FvK with bending (fvkfem.theory.axisym_fvk, design.md reference
  theory item 4) is the exact reference of the axisymmetric branch; the same check as
  tests/fem/test_vs_axisym.py through the user-facing pipeline; case.yaml in this folder
check: fvkfem.validation.checks_fem:check_taut_drop_vs_1d
quick: true
params:
  refinements: [0.25, 0.35, 0.5, 0.7, 1.0]
  refinements_quick: [0.25, 0.35, 0.5]
  tol: 5.0e-3
  w0_rate_window: [-1.4, -0.7]
