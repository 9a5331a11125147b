"""Issue 15 item 5: a full-disc wrinkled run checked against cyclic sectors of 360°/N.

    python3 validation/benchmarks/full_disc_vs_sector.py FULL/summary.json SECTOR/summary.json ...

Prints, for the full disc, the wrinkle number and the path events that produced it
(onset, wrinkle-number changes), then for each sector run (same case, ``sector: 360/N``)
the relative differences of T_I, the wrinkle extents L_I, L_O (amplitude criterion of
``summary.wrinkles``), the stress extent (Lamé fit), the wrinkle amplitude and the total
energy per full sheet at the path's last step (``path[-1].energy``, problem units; a
sector's times its 360°/angle copies). Nothing is run here.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def _load(path: str) -> dict:
    return json.loads(Path(path).read_text())


def quantities(s: dict) -> dict[str, float | None]:
    """The compared numbers of one summary (SI)."""
    w = s.get("wrinkles") or {}
    path = s.get("path") or []
    copies = 360.0 / float(s["sector_deg"]) if s.get("sector_deg") else 1.0
    return {"T_I": s.get("T_I"), "L_I": w.get("L_I"), "L_O": w.get("L_O"),
            "L_O_stress": (s.get("stress_extent") or {}).get("lame_fit"),
            "amplitude": w.get("amplitude"),
            "energy": copies * path[-1]["energy"] if path else None,
            "hoop_mean_over_S": (s.get("hoop_stress") or {}).get("mean_over_S")}


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__)
        return 2
    full = _load(argv[0])
    qf = quantities(full)
    w = full.get("wrinkles") or {}
    print(f"full disc: {full.get('name')}, {full.get('dofs')} DOFs, "
          f"{full.get('wall_time_s', 0.0):.0f} s, N = {w.get('number')}")
    for ev in full.get("events") or []:
        if ev.get("event") in ("onset", "wrinkle number change", "primary branch lost"):
            what = {k: ev.get(k) for k in ("critical_m", "from", "to", "n_negative",
                                           "wrinkle_number") if ev.get(k) is not None}
            print(f"  event {ev['event']} at eps^-1 = {ev['eps_inv']:.4g}: {what}")
    print("| run | DOFs | sector deg | N | " + " | ".join(qf) + " |")
    print("|---|---|---|---|" + "---|" * len(qf))
    print(f"| full disc | {full.get('dofs')} | – | {w.get('number')} | " +
          " | ".join(f"{v:.6g}" if v is not None else "–" for v in qf.values()) + " |")
    for p in argv[1:]:
        s = _load(p)
        q = quantities(s)
        cells = []
        for k, v in q.items():
            ref = qf[k]
            if v is None or ref is None:
                cells.append("–")
            elif k == "hoop_mean_over_S":
                cells.append(f"{v:.4g} ({ref - v:+.2e} abs)")
            else:
                cells.append(f"{v:.6g} ({(ref - v) / abs(v):+.2e})")
        print(f"| {s.get('name')} | {s.get('dofs')} | {s.get('sector_deg')} | "
              f"{(s.get('wrinkles') or {}).get('number')} | " + " | ".join(cells) + " |")
    print("(in brackets: (full disc - sector) / sector; hoop stress: absolute difference)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
