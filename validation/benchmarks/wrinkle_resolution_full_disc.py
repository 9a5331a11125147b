"""Elements per wrinkle wavelength for Morley and Argyris on a full disc (issue 15 item 2):
wrinkle_resolution_full_disc.md.

    python3 validation/benchmarks/wrinkle_resolution_full_disc.py OUT --element morley --n 0,6,12,18
    python3 validation/benchmarks/wrinkle_resolution_full_disc.py OUT --table

The quickstart's drop (cases/quickstart.yaml, ε⁻¹ = 995) on the full disc (`sector:
none`: Argyris has no cyclic sectors), reached without a path: `model.initial_state:
tension_field` (the 2D tension field seeded with wrinkles and relaxed by energy descent,
fvkfem.workflow.seed). Only the wrinkled zone's size changes: `discretization.h_wrinkle`
= λ_I / n, λ_I = 2π L_I / 21 with L_I = 0.916 mm (the inner extent and wrinkle number
the default run of either element finds); n = 0 is the designed mesh as it is. The mesh's
own n (``wrinkles.elements_per_wavelength``: the wavelength over the mean edge, area-
weighted median over the measured zone) is what the table reports. Each run is one
``fvkfem run --allow-coarse --quiet``, one thread, fields and pictures off, in
OUT/ELEMENT_nN.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import yaml
from wrinkle_resolution import run_cases      # this folder heads the import path

ROOT = Path(__file__).resolve().parents[2]
N_M = 21                     # wrinkle number the default runs find
L_I = 0.9160e-3              # their inner extent [m]
LAMBDA_I = 2.0 * math.pi * L_I / N_M


def case_for(element: str, n: float) -> dict:
    text = (ROOT / "cases" / "quickstart.yaml").read_text()
    c = yaml.safe_load(text.replace("2.2e7", "22000000.0"))
    c.pop("continuation")
    c["name"] = f"{element}_n{n:g}"
    c["discretization"].update(sector="none", element=element)
    if n > 0:
        c["discretization"]["h_wrinkle"] = float(f"{LAMBDA_I / n:.6g}")
    c["model"]["initial_state"] = "tension_field"
    c["output"] = {"fields": False, "pictures": False}
    return c


def run(out: Path, element: str, ns: list[float]) -> None:
    run_cases(out, [case_for(element, n) for n in ns])


def rows(out: Path) -> list[dict]:
    res = []
    for f in sorted(out.glob("*_n*/summary.json")):
        s = json.loads(f.read_text())
        el, n = f.parent.name.rsplit("_n", 1)
        w = s.get("wrinkles") or {}
        res.append({"element": el, "nominal n": float(n), "status": s.get("status"),
                    "DOFs": s.get("dofs"), "wall s": s.get("wall_time_s"),
                    "descent iterations": s.get("newton_iterations"),
                    "N": w.get("number"), "mesh n": w.get("elements_per_wavelength"),
                    "amplitude um": None if w.get("amplitude") is None else w["amplitude"] * 1e6,
                    "T_I": s.get("T_I"), "L_I mm": None if w.get("L_I") is None else w["L_I"] * 1e3,
                    "L_O mm": None if w.get("L_O") is None else w["L_O"] * 1e3,
                    "stable": ((s.get("stability") or {}).get("final_state") or {}).get("stable")})
    res.sort(key=lambda r: (r["element"], r["mesh n"] or 0.0))
    return res


def table(out: Path) -> None:
    rs = rows(out)
    keys = list(rs[0])
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for r in rs:
        print("| " + " | ".join("–" if r[k] is None else (f"{r[k]:.5g}" if isinstance(r[k], float)
                                                         else str(r[k])) for k in keys) + " |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--element", default="morley")
    ap.add_argument("--n", default="0,6,12,18")
    ap.add_argument("--table", action="store_true")
    a = ap.parse_args()
    if a.table:
        table(Path(a.out))
    else:
        run(Path(a.out), a.element, [float(x) for x in a.n.split(",")])


if __name__ == "__main__":
    main()
