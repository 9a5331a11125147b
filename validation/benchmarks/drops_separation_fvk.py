"""Issue 17 item 3 with full FvK: two equal drops against their separation, and one drop
alone at the place of the second, on the scene of the validation case
``drops_interaction`` (``drops_two_tft``'s on a larger sheet), outside the validation
runner: other sheets, bendabilities and separations.

Write the case files (pair at d = 4, 8 R and the lone drop at (d/2, 0); the sheet
radius and the bendability as given):

    python3 validation/benchmarks/drops_separation_fvk.py cases OUT --R-out 16e-3 --eps 300 --d 4,8

run each with ``OMP_NUM_THREADS=1 fvkfem run OUT/NAME.yaml --out OUT/NAME``, then print
the table of the finished runs (per drop: N, T_I, the errors against the scene's own 2D
tension field, the amplitude extents, the onset and the wrinkle-number changes):

    python3 validation/benchmarks/drops_separation_fvk.py table OUT/*/summary.json
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import yaml


def write_cases(out: Path, R_out: float, eps_inv: float, separations: list[float]) -> None:
    """The validation case ``drops_interaction``'s runs (its scene, R_out and ε⁻¹ as
    given), named with the sheet and the bendability."""
    from fvkfem.validation.checks_interaction import separation_cases
    from fvkfem.validation.registry import load_case
    out.mkdir(parents=True, exist_ok=True)
    prm = dict(load_case("drops_interaction").params["scene"], R_out=R_out)
    tag = f"{R_out / float(prm['drop_radius']):g}R_e{eps_inv:g}"
    for name, case in separation_cases(prm, eps_inv, separations, refinement=1.0).items():
        case["name"] = f"{name}_{tag}"
        (out / f"{case['name']}.yaml").write_text(yaml.safe_dump(case, sort_keys=False))
        print(out / f"{case['name']}.yaml")


def table(summaries: list[str]) -> None:
    print("| run | DOFs | wall s | onset eps^-1 (m) | N changes | drop | N | T_I [N/m] | "
          "T_I vs TFT | hoop / S | L_I stress err | L_O stress err | L_I, L_O amplitude "
          "[mm] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for f in summaries:
        s = json.loads(Path(f).read_text())
        ev = s.get("events") or []
        on = next((e for e in ev if e.get("event") == "onset"), {})
        ch = ", ".join(f"{e['from']}->{e['to']} at {e['eps_inv']:.4g}" for e in ev
                       if e.get("event") == "wrinkle number change") or "none"
        for d in s.get("drops") or []:
            e = (d.get("errors") or {}).get("vs_tension_field_2d") or {}
            w = d.get("wrinkles") or {}
            print(f"| {s.get('name')} | {s.get('dofs')} | {s.get('wall_time_s', 0):.0f} | "
                  f"{on.get('eps_inv', float('nan')):.4g} ({on.get('critical_m')}) | {ch} | "
                  f"{(d.get('index') or 0) + 1} | {w.get('number')} | {d.get('T_I'):.5g} | "
                  f"{e.get('T_I', float('nan')):+.4f} | {e.get('hoop_mean_over_S', float('nan')):.4f} | "
                  f"{e.get('L_I_stress_mean_abs', float('nan')):.3f} | "
                  f"{e.get('L_O_stress_mean_abs', float('nan')):.3f} | "
                  f"{w.get('L_I', float('nan')) * 1e3:.3f}, {w.get('L_O', float('nan')) * 1e3:.3f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("cases")
    c.add_argument("out", type=Path)
    c.add_argument("--R-out", type=float, default=16e-3)
    c.add_argument("--eps", type=float, default=300.0)
    c.add_argument("--d", default="4,8", help="separations in units of R")
    t = sub.add_parser("table")
    t.add_argument("summaries", nargs="+")
    a = ap.parse_args()
    if a.cmd == "cases":
        write_cases(a.out, a.R_out, a.eps, [float(v) for v in a.d.split(",")])
    else:
        table(a.summaries)


if __name__ == "__main__":
    main()
