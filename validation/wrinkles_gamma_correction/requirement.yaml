requirement: >-
  At a contact angle of 60 deg and a fixed bending parameter alpha = eps^-1 (gamma/Y)^(-1/3)
  sin^(2/3)(theta) = 3e4, the part of the wrinkled drop's T_I error against the leading
  order that changes with gamma/Y (1e-3, 1e-4, 1e-5) falls like a power of gamma/Y with a
  fitted exponent within [0.23, 0.43] of the predicted 1/3, separating the finite-gamma/Y
  correction from the finite-bendability one.
source: >-
  Paper (seed 000) section 3 (leading order in (gamma/Y)^(1/3); the horizontal pull
  gamma cos(theta) is O((gamma/Y)^(1/3)) relative to T*); issue 5 item 5 (separate the
  finite-gamma/Y correction, which falls like (gamma/Y)^(1/3), from the finite-bendability
  one).
check: fvkfem.validation.checks_wrinkles:check_wrinkles_gamma_correction
quick: false
params:
  theta_deg: 60.0
  tau_bar: 0.1
  alpha: 3.0e+4
  sector_m: 24
  gamma_tildes: [1.0e-3, 1.0e-4, 1.0e-5]
  exponent_window: [0.23, 0.43]
  refinement: 1.0
