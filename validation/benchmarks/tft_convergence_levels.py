"""The centred-drop tension-field errors at more refinements than tft_convergence uses.

    python3 validation/benchmarks/tft_convergence_levels.py LEVELS [ETA [BAND]]
    python3 validation/benchmarks/tft_convergence_levels.py 0.5,0.7,1.0,1.4,2.0,2.8 1e-8

Each level is :func:`fvkfem.validation.checks_tension_field.drop_run` (tau_bar = 0.1,
gamma/Y = 1e-5, theta = 90 deg, h ~ 1/refinement) with regularisation ``eta``; prints the
relative errors against the leading-order TFT and the change at 10 eta. ``BAND`` (a
probe): the width of the contact-line flux band fixed at BAND x R on every level instead
of :func:`fvkfem.analysis.tension_field_2d.flux_band` (max(0.4 R, 6 h) since session 9;
max(0.15 R, 6 h) before).
"""

from __future__ import annotations

import sys

import fvkfem.analysis.tension_field_2d as tf2d
from fvkfem.validation.checks_tension_field import drop_run

KEYS = ("err T_I", "err T_O", "err phi", "err L_I", "err L_O", "max change at 10 eta")

if __name__ == "__main__":
    levels = [float(a) for a in sys.argv[1].split(",")]
    eta = float(sys.argv[2]) if len(sys.argv) > 2 else 1e-8
    if len(sys.argv) > 3:
        band = float(sys.argv[3])
        tf2d.flux_band = lambda mesh, center, R, others=(): band * R
    for r in levels:
        row = drop_run(0.1, 1e-5, 90.0, r, eta=eta)
        print(f"{r:g} {row['dofs']} " + " ".join(f"{k} {row[k]:+.3e}" for k in KEYS)
              + f" t {row['time']:.1f}", flush=True)
