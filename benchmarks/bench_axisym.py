"""Wall time of the axisymmetric FvK-with-bending solvers (not a test).

Grid: bendability eps^-1 = gamma R^2/B in {1e2, 1e4, 1e6} x gamma/Y in {1e-2, 1e-4, 1e-6};
drop R = 1 mm, gamma = 0.072 N/m, theta = 60 deg, R_out = 8 R, nu = 0.3, clamped edge with
T_pre = (gamma^2 Y sin^2 theta)^(1/3) (tau_bar_pre = 1), free slope.  For each point:
solve_bvp at rtol 1e-6 and 1e-8, the FE cross-check (refine 1), and the relative
differences of T_I, T_O, w(0) between them.

Usage:  python benchmarks/bench_axisym.py [--out bench_axisym.json] [--quick]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from fvkfem.theory.axisym_fe import solve_axisym_fe  # noqa: E402
from fvkfem.theory.axisym_fvk import AxisymFvKProblem, DropLoad, solve_axisym_fvk  # noqa: E402

NU, R, GAMMA, THETA, RATIO = 0.3, 1e-3, 0.072, 60.0, 8.0


def problem(gamma_tilde: float, bendability: float) -> AxisymFvKProblem:
    Y = GAMMA / gamma_tilde
    B = GAMMA * R ** 2 / bendability
    t = math.sqrt(12 * (1 - NU ** 2) * B / Y)
    S = (GAMMA ** 2 * Y * math.sin(math.radians(THETA)) ** 2) ** (1 / 3)
    return AxisymFvKProblem(E=Y / t, t=t, nu=NU, R_out=RATIO * R,
                            drop=DropLoad(R, GAMMA, THETA), T_pre=S)


def rel(a: float, b: float) -> float:
    return abs(a - b) / abs(b)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="bench_axisym.json")
    ap.add_argument("--quick", action="store_true", help="rtol 1e-6 only, no FE")
    args = ap.parse_args()
    rows = []
    for einv in (1e2, 1e4, 1e6):
        for gt in (1e-2, 1e-4, 1e-6):
            p = problem(gt, einv)
            row = {"bendability": einv, "gamma_tilde": gt,
                   "alpha": einv * gt ** (-1 / 3)}
            t0 = time.perf_counter()
            s6 = solve_axisym_fvk(p, rtol=1e-6)
            row["bvp_rtol1e-6"] = {"wall_time_s": time.perf_counter() - t0, "nodes": s6.nodes,
                                   "iterations": s6.iterations,
                                   "steps": s6.continuation_steps,
                                   "T_I": s6.T_I, "T_O": s6.T_O, "w0": s6.center_deflection,
                                   "ell_star_over_R": s6.ell_star / R}
            if not args.quick:
                t0 = time.perf_counter()
                s8 = solve_axisym_fvk(p, rtol=1e-8)
                row["bvp_rtol1e-8"] = {"wall_time_s": time.perf_counter() - t0,
                                       "nodes": s8.nodes, "T_I": s8.T_I, "T_O": s8.T_O,
                                       "w0": s8.center_deflection}
                t0 = time.perf_counter()
                f = solve_axisym_fe(p)
                row["fe_refine1"] = {"wall_time_s": time.perf_counter() - t0,
                                     "elements": f.n_elements, "T_I": f.T_I, "T_O": f.T_O,
                                     "w0": f.center_deflection}
                row["rel_diff_bvp6_bvp8"] = [rel(s6.T_I, s8.T_I), rel(s6.T_O, s8.T_O),
                                             rel(s6.center_deflection, s8.center_deflection)]
                row["rel_diff_fe_bvp8"] = [rel(f.T_I, s8.T_I), rel(f.T_O, s8.T_O),
                                           rel(f.center_deflection, s8.center_deflection)]
            rows.append(row)
            print(json.dumps({k: v for k, v in row.items()}, default=float)[:400], flush=True)
    out = {"machine": platform.platform(), "python": platform.python_version(),
           "cpu_count": os.cpu_count(), "results": rows}
    with open(args.out, "w") as fh:
        json.dump(out, fh, indent=1)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
