requirement: >-
  Two equal drops on a clamped sheet (R_out = 16 R) tend to one drop alone at the same
  place as their separation grows: in full-sheet FvK at eps^-1 = 3e2, at d = 8 R each drop
  of the pair has a wrinkle number in the lone drop's band of stable wrinkle numbers
  (states of N + s wrinkles made from the lone drop's end state and descended to stable
  equilibria; its own N in it too), T_I within 1 % and the amplitude extents
  L_I, L_O within 5 % of it, and from d = 4 R to 8 R the largest |T_I| and |L_O| deviation
  falls; at 4 R the zones interact (|L_O| deviation > 10 %). The 2D tension field of the
  same scene (d = 4, 6, 8, 12 R) agrees at d >= 8 R with the lone drop under the pretension
  raised by the other drop's far field within 1.5 % in T_I, L_I and L_O, and shows the
  interaction at 4 R (> 10 % in L_O).
source: >-
  Issue 17 item 3 (interaction of two equal drops against the separation, tending to the
  single-drop values at >= 8 R); paper (seed 000) section 4.2.2 (several drops on one
  sheet); the far-field rise of the isotropic background tension Delta A = T_inf - T_pre
  from the axisymmetric leading-order theory (fvkfem.studies.drops.background_rise; Lame
  field sigma_rr + sigma_tt = 2A outside the wrinkled zone), of size ~5 % in L_O on this
  sheet by the tension field (validation/benchmarks/drops_interaction.md), which sets the
  5 % bound of the FvK extents against the plain lone drop. The band replaces "the lone
  drop's wrinkle number" after the first full run (2026-12-18): the pair ended at N = 10,
  the lone drop at 9, and both are stable states of a lone drop at this bendability
  (studies.band; the centred drop's sector scan gives N* = 10.9); the band was the
  decision named in drops_interaction.md before it was measured.
check: fvkfem.validation.checks_interaction:check_drops_interaction
quick: false
params:
  # the scene of drops_two_tft (pretension 0.035 N/m: wrinkled at eps^-1 = 3e2) on a 16 R
  # sheet, so that the pair at 8 R keeps its zones (L_O ~ 3.3-3.8 R) clear of the clamp
  scene:
    young_modulus: 2.2e7
    thickness: 3.3e-6
    poisson_ratio: 0.3
    R_out: 16.0e-3
    drop_radius: 1.0e-3
    surface_tension: 0.072
    contact_angle: 90.0
    pretension: 0.035
    continuation_start: 50.0
  bendability: 300.0
  separations: [4.0, 8.0]
  # the lone drop's band of stable wrinkle numbers at d >= far: N + s, s in band_shifts
  band_shifts: [-1, 0, 1, 2]
  far: 8.0
  refinement: 1.0
  tension_field:
    separations: [4.0, 6.0, 8.0, 12.0]
    refinement: 0.5
  bounds:
    far_T_I: 0.01
    far_extent: 0.05
    near_L_O: 0.10
    tft_far: 0.015
