"""The band of stable wrinkle numbers of a drop at a run's end (drops_interaction.md).

    python3 validation/benchmarks/wrinkle_band.py RUN [--case CASE.yaml]
        [--shifts -1,0,1,2] [--drop K] [--json OUT.json]

:func:`fvkfem.studies.band.run_band` on the run folder RUN (its case: RUN/case.yaml unless
given): from the state of its last checkpoint, the states of N + s wrinkles about drop K,
each descended to a stable equilibrium and analysed. Prints one row per shift: the seeded
and end wrinkle numbers, the energy against the run's own end state (s = 0), T_I, the
amplitude extents and the amplitude, the descent's iterations and negative eigenvalues,
and the time; then the band and the preferred N.
"""

from __future__ import annotations

import argparse
import json
import subprocess
from datetime import datetime, timezone
from pathlib import Path

from fvkfem.studies.band import end_number, run_band


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--case", default=None)
    ap.add_argument("--shifts", default="-1,0,1,2")
    ap.add_argument("--drop", type=int, default=0)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    out = run_band(Path(a.run), [int(s) for s in a.shifts.split(",")], drop=a.drop,
                   case=Path(a.case) if a.case else None)
    rows = out["rows"]
    e0 = next((r["energy"] for r in rows if r["shift"] == 0 and r.get("converged")), None)
    print("\n| shift | seeded N | end N | (E − E(s = 0))/|E(s = 0)| | T_I [N/m] | L_I [mm] "
          "| L_O [mm] | amplitude [µm] | iterations | negative eigenvalues | s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        e, d = r.get("energy"), r.get("drop") or {}
        rel = "–" if e is None or e0 is None else f"{(e - e0) / abs(e0):+.3e}"
        f = lambda v, s=1.0, p=".5g": "–" if v is None else format(v * s, p)  # noqa: E731
        inert = r.get("inertia")
        print(f"| {r['shift']:+d} | {r['seeded N']} | {end_number(r)} | {rel} | "
              f"{f(d.get('T_I'))} | {f(d.get('L_I'), 1e3, '.4g')} | "
              f"{f(d.get('L_O'), 1e3, '.4g')} | {f(d.get('amplitude'), 1e6, '.4g')} | "
              f"{r['iterations']}{'' if r['converged'] else ' (not converged)'} | "
              f"{'–' if inert is None else inert[1]} | {r['seconds']:.0f} |")
    print(f"\nband of stable N: {out['band']}; least energy at N = {out['preferred']}; "
          f"the run's own N = {out['path_N']} ({out['dofs']} DOFs, {out['wall_s']:.0f} s)")
    if a.json:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, cwd=Path(__file__).parent).stdout.strip()
        out.update(commit=commit,
                   date=datetime.now(timezone.utc).isoformat(timespec="seconds"))
        Path(a.json).write_text(json.dumps(out, indent=1, default=str))


if __name__ == "__main__":
    main()
