requirement: >-
  Every entry of the stiff and extreme matrix (gamma/Y in {1e-6, 1e-4, 1e-2, 1e-1},
  tau_bar in {1e-3, 1e-1, 1, 1e2, 1e3}, theta_Y in {5, 90, 175} deg, R_out/R in {5, 8,
  100}, eps^-1 from 1 to 1e6, a drop close to the edge, a wrinkled case on a too-coarse
  mesh), run as a user runs it, either converges to an answer verified against the 1D
  full FvK, the theory or its own refinement, or stops with a typed diagnostic naming the
  cause -- never NaN, an untyped error or an unverified number.
source: >-
  Issue 6 (stiff and extreme matrix); references: the 1D full FvK with bending
  (fvkfem.theory.axisym_fvk), the exact contact-line jump T_O - T_I = gamma cos theta,
  leading-order membrane theory and TFT (paper seed 000, App. A.2, corrections
  O((gamma/Y)^(1/3)), section 3); condition estimates by Higham & Tisseur (2000) block
  1-norm estimation (scipy.sparse.linalg.onenormest)
check: fvkfem.validation.extreme:check_extreme_matrix
quick: true
params:
  max_dofs_2d: 4.0e+5
  tol_2d: 5.0e-3
  c_lo: 3.0
