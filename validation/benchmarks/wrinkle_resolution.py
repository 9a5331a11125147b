"""Elements per wrinkle wavelength, measured (issue 15 item 2): wrinkle_resolution.md.

    python3 validation/benchmarks/wrinkle_resolution.py OUT --element morley --n 4,6,8,12,16,24
    python3 validation/benchmarks/wrinkle_resolution.py OUT --table
    python3 validation/benchmarks/wrinkle_resolution.py OUT --calibrate --element morley [--n-min 12]

The quickstart (its sector of one wavelength of m_c = 23, ε⁻¹ = 995), continued from
ε⁻¹ = 500 (below its onset near 805), with only the wrinkle ring's size changed:
``discretization.h_wrinkle`` = λ_I / n, λ_I = 2π L_I / 23 (L_I: the leading-order
tension-field inner extent, 0.905 mm; the ring's size grows with r, so n is the number of
elements per wavelength at the ring's inner edge and at every radius of it). The contact
line, wet disc and far field keep their default sizes. Each n is one ``fvkfem run
--allow-coarse`` (one thread, fields and pictures off), in OUT/ELEMENT_nN.

The table gives, per run, the DOFs, the wall time and the relative difference from the
finest n of the same element in the amplitude, T_I, φ and the extents; and the rate p of
|amplitude(n) / amplitude(n_max) − 1| ~ C n^-p fitted over the other n (at least three).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[2]
N_M = 23                    # m_c of the quickstart (its sector)
L_I = 0.905e-3              # leading-order TFT inner extent [m] (cases/quickstart.yaml)
LAMBDA_I = 2.0 * math.pi * L_I / N_M


def case_for(element: str, n: float, start: float) -> dict:
    c = yaml.safe_load((ROOT / "cases" / "quickstart.yaml").read_text())
    c["name"] = f"{element}_n{n:g}"
    c["discretization"].update(element=element, h_wrinkle=float(f"{LAMBDA_I / n:.6g}"))
    c["continuation"]["start"] = float(start)
    c["output"] = {"fields": False, "pictures": False}
    return c


def run(out: Path, element: str, ns: list[float], start: float) -> None:
    run_cases(out, [case_for(element, n, start) for n in ns])


def run_cases(out: Path, cases: list[dict]) -> None:
    """Each case as ``fvkfem run CASE --out OUT/NAME --allow-coarse --quiet`` on one
    thread (a folder with a summary is kept, not run again)."""
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    for c in cases:
        f = out / f"{c['name']}.yaml"
        f.write_text(yaml.safe_dump(c, sort_keys=False))
        if (out / c["name"] / "summary.json").is_file():
            print(f"{c['name']}: done before, kept")
            continue
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-m", "fvkfem", "run", str(f), "--out",
                            str(out / c["name"]), "--allow-coarse", "--quiet"], env=env)
        print(f"{c['name']}: exit {p.returncode}, {time.perf_counter() - t0:.0f} s", flush=True)


def _values(s: dict) -> dict:
    w = s.get("wrinkles") or {}
    return {"N": w.get("number"), "amplitude": w.get("amplitude"), "T_I": s.get("T_I"),
            "phi": s.get("phi"), "L_I": w.get("L_I"), "L_O": w.get("L_O")}


def table(out: Path) -> None:
    runs: dict[str, list[tuple[float, dict]]] = {}
    for f in sorted(out.glob("*_n*/summary.json")):
        s = json.loads(f.read_text())
        el, n = f.parent.name.rsplit("_n", 1)
        runs.setdefault(el, []).append((float(n), s))
    for el, rows in runs.items():
        rows.sort(key=lambda r: r[0])
        ref = _values(rows[-1][1])
        print(f"\n{el} (reference: n = {rows[-1][0]:g})\n")
        print("| n | DOFs | wall s | status | N | amplitude [µm] | δ amplitude | δT_I | δφ "
              "| δL_I | δL_O |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        errs = []
        for n, s in rows:
            v = _values(s)

            def d(q):
                a, b = v.get(q), ref.get(q)
                return None if a is None or not b else a / b - 1.0
            dv = {q: d(q) for q in ("amplitude", "T_I", "phi", "L_I", "L_O")}
            if n != rows[-1][0] and dv["amplitude"] is not None:
                errs.append((n, abs(dv["amplitude"])))
            fmt = lambda x: "–" if x is None else f"{x:+.2e}"  # noqa: E731
            amp = v.get("amplitude")
            print(f"| {n:g} | {s.get('dofs')} | {s.get('wall_time_s', 0):.0f} | "
                  f"{s.get('status')} | {v['N']} | "
                  f"{'–' if amp is None else f'{amp * 1e6:.4f}'} | "
                  + " | ".join(fmt(dv[q]) for q in ("amplitude", "T_I", "phi", "L_I", "L_O"))
                  + " |")
        if len(errs) >= 3:
            n_, e_ = np.array(errs).T
            p = -np.polyfit(np.log(n_), np.log(e_), 1)[0]
            print(f"\namplitude: |δ| ~ n^-p with p = {p:.2f} over n = "
                  f"{', '.join(f'{x:g}' for x in n_)}")


def calibrate(out: Path, element: str, n_min: float) -> None:
    """n of each run's mesh (:func:`fvkfem.analysis.resolution.elements_per_wavelength`
    over the run's own amplitude extents and N), and the law A(n)/A(∞) − 1 ≈ e10 (n/10)^-p
    fitted with A(∞) to A(n) = A(∞) + C n^-p over the meshes with n >= ``n_min`` (the
    coarser ones are pre-asymptotic: reported, not fitted)."""
    from scipy.optimize import curve_fit

    from fvkfem.analysis.resolution import elements_per_wavelength
    from fvkfem.case.loader import load_case
    from fvkfem.case.scene import Scene
    from fvkfem.numerics.context import SolverContext
    from fvkfem.workflow import mesh
    from fvkfem.workflow.reference import reference_predictions

    pts = []
    for f in sorted(out.glob(f"{element}_n*/summary.json"), key=lambda f: float(
            f.parent.name.rsplit("_n", 1)[1])):
        s = json.loads(f.read_text())
        scene = Scene.from_case(load_case(out / f"{f.parent.name}.yaml"))
        ref = reference_predictions(scene, SolverContext())
        b = mesh.build(scene, ref, mesh.plan(scene, ref), allow_coarse=True)
        w, L = s["wrinkles"], scene.length_scale
        n = elements_per_wavelength(b.mesh.p, b.mesh.t, scene.drop_center(0),
                                    w["L_I"] / L, w["L_O"] / L, w["number"])
        pts.append((float(f.parent.name.rsplit("_n", 1)[1]), n, w["amplitude"]))
        print(f"nominal n {pts[-1][0]:g}: mesh n = {n:.3g}, amplitude {w['amplitude']:.6g} m",
              flush=True)
    nom, n, A = (np.array(x) for x in zip(*pts))
    law = lambda x, a, c, p: a + c * x**-p  # noqa: E731
    fit = n >= n_min
    if fit.sum() < 4:
        raise SystemExit(f"{fit.sum()} meshes with n >= {n_min:g}: the fit needs 4 (3 "
                         "parameters and one to spare)")
    (a_inf, c, p), _ = curve_fit(law, n[fit], A[fit],
                                 p0=(A[-1], (A[fit][0] - A[-1]) * n[fit][0], 1.5))
    e10 = c * 10.0**-p / a_inf
    print(f"\nA(inf) = {a_inf:.6g} m, p = {p:.3f}, e10 = {e10:.4f}: "
          f"A(n)/A(inf) - 1 = {e10:.3g} (n/10)^-{p:.2f} over mesh n = {n[fit].min():.3g} .. "
          f"{n.max():.3g}")
    print("| nominal n | mesh n | A / A(inf) − 1 | law |")
    print("|---|---|---|---|")
    for a, b_, x in zip(nom, n, A):
        print(f"| {a:g} | {b_:.3g} | {x / a_inf - 1:+.4f} | {e10 * (b_ / 10) ** -p:+.4f}"
              f"{'' if b_ >= n_min else ' (not fitted)'} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--element", default="morley")
    ap.add_argument("--n", default="4,6,8,12,16,24")
    ap.add_argument("--start", type=float, default=500.0)
    ap.add_argument("--table", action="store_true")
    ap.add_argument("--calibrate", action="store_true")
    ap.add_argument("--n-min", type=float, default=12.0)
    a = ap.parse_args()
    if a.calibrate:
        calibrate(Path(a.out), a.element, a.n_min)
    elif a.table:
        table(Path(a.out))
    else:
        run(Path(a.out), a.element, [float(x) for x in a.n.split(",")], a.start)
        table(Path(a.out))


if __name__ == "__main__":
    main()
