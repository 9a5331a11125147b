requirement: >-
  The far-field tension at which the axisymmetric state of a centred drop first becomes
  unstable to a Fourier mode (per-m stability of the 1D full FvK state) approaches the
  membrane onset tau_bar_c = 0.2297 as the bendability grows, with tau_c - tau_onset
  decaying like a power of eps (fitted exponent within the window).
source: >-
  Paper (seed 000) App. A.2.1 (onset of hoop compression tau_c = k^(1/3) = 0.2297);
  issue 7 acceptance ("onset tau_inf -> 0.2297 as eps -> 0, fitted trend"); design.md
  Wrinkles (onset approaches its membrane limit slowly, about eps^(1/4))
check: fvkfem.validation.checks_theory:check_drop_onset_fourier
quick: true
params:
  gamma_tilde: 1.0e-4
  rho: 20.0
  bendabilities_quick: [1.0e+2, 1.0e+3, 1.0e+4]
  bendabilities: [1.0e+2, 1.0e+3, 1.0e+4, 1.0e+5]
  exponent_window: [0.18, 0.30]
  deficit_bound_at_largest: 0.07
