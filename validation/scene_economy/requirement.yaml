requirement: >-
  A scene does only what it needs: without drops no contact-line load is assembled, with
  model.stability false there is no Fourier scan, no 2D eigen-analysis and no branch
  switch, and model.axisymmetric true runs the 1D solver without building a mesh or a 2D
  problem (structural facts asserted; phase timings of paired runs reported as ratios).
source: >-
  Issue 6 deliverable 3 (scene economy); design.md (pipeline: only what the scene needs);
  fvkfem/pipeline.py module docstring; timings from RunRecord phases (summary.json)
check: fvkfem.validation.economy:check_scene_economy
quick: true
