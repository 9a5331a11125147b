"""Benchmark of whole ``fvkfem run`` jobs: wall time per phase, Newton iterations per
continuation step, DOFs and peak memory, and (on sectors) the full-sheet equivalent.

Each case runs in a fresh subprocess (``fvkfem run CASE --out DIR --quiet``) so the peak
resident memory (``ru_maxrss`` of the child) is the job's own. The full-sheet estimate of a
sector run scales its DOFs by 360°/angle and its memory and time by the cost law measured
by ``fvkfem bench`` (time per Newton step ∝ n^1.21, memory ∝ n; see
validation/benchmarks/bench.json), so the comparison is stated, not guessed.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable

from fvkfem.io.results import atomic_write_text, machine_info, write_json

#: cost law of the drop scene measured by ``fvkfem bench`` (validation/benchmarks/bench.md)
TIME_EXPONENT = 1.21
MEM_BYTES_PER_DOF = 14.9e9 / 977e3


def run_one(case: Path, out: Path, *, refinement: float | None = None,
            extra: list[str] | None = None) -> dict[str, Any]:
    """Run one case in a subprocess; returns its summary plus wall time and peak RSS."""
    cmd = [sys.executable, "-m", "fvkfem", "run", str(case), "--out", str(out), "--quiet"]
    if refinement is not None:
        cmd += ["--refinement", str(refinement)]
    cmd += list(extra or [])
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=os.environ.copy())
    wall = time.perf_counter() - t0
    peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    summary_path = out / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.is_file() else {}
    return {"case": str(case), "exit_code": proc.returncode, "wall_s": wall,
            # ru_maxrss is the max over all children so far: exact for the first run, an
            # upper bound after that (runs are ordered small to large)
            "peak_rss_gb": max(peak_kb, before) * 1024 / 1e9,
            "stderr_tail": proc.stderr[-2000:] if proc.returncode else "",
            "summary": summary}


def describe(run: dict[str, Any]) -> dict[str, Any]:
    """The benchmark numbers of one run."""
    s = run["summary"]
    path = s.get("path") or []
    cont = [p for p in path if p.get("method") != "branch-switch"]
    its = [p["iterations"] for p in path]
    its_cont = [p["iterations"] for p in cont[1:]]       # the first point is the start
    sector = s.get("sector_deg")
    dofs = s.get("dofs")
    copies = 360.0 / sector if sector else 1.0
    row = {"case": Path(run["case"]).stem, "status": s.get("status"), "dofs": dofs,
           "sector_deg": sector, "wall_s": run["wall_s"], "peak_rss_gb": run["peak_rss_gb"],
           "timings_s": s.get("timings_s"), "steps": len(path),
           "newton_per_step_all": (sum(its) / len(its)) if its else None,
           "newton_per_continuation_step": (sum(its_cont) / len(its_cont)) if its_cont else None,
           "branch_switch_iterations": [p["iterations"] for p in path
                                        if p.get("method") == "branch-switch"],
           "eps_range": [path[0]["eps_inv"], path[-1]["eps_inv"]] if path else None,
           "N": (s.get("wrinkles") or {}).get("number"),
           # the physics of the run, so a benchmark row is also a result
           "wrinkles": s.get("wrinkles"), "errors": s.get("errors"),
           "hoop_stress": s.get("hoop_stress")}
    if sector and dofs:
        n_full = dofs * copies
        solve = (s.get("timings_s") or {}).get("solve") or 0.0
        row.update(full_sheet_dofs_estimate=n_full,
                   full_sheet_solve_s_estimate=solve * copies ** TIME_EXPONENT,
                   full_sheet_memory_gb_estimate=n_full * MEM_BYTES_PER_DOF / 1e9)
    return row


def study(cases: list[tuple[Path, float | None]], workdir: Path,
          log: Callable[[str], None] = print) -> dict[str, Any]:
    rows = []
    for case, refinement in cases:
        out = workdir / Path(case).stem
        log(f"[bench] fvkfem run {case} (refinement {refinement or 'case'}) ...")
        r = run_one(Path(case), out, refinement=refinement)
        row = describe(r)
        log(f"[bench]   {row['status']} in {row['wall_s']:.1f} s, {row['dofs']} DOFs, "
            f"{row['peak_rss_gb']:.2f} GB, Newton/step {row['newton_per_continuation_step']}")
        if r["exit_code"]:
            row["error"] = r["stderr_tail"]
        rows.append(row)
    return {"machine": machine_info(), "rows": rows, "time_exponent": TIME_EXPONENT,
            "mem_bytes_per_dof": MEM_BYTES_PER_DOF}


def write_report(data: dict[str, Any], out: Path, command: str) -> list[Path]:
    out.parent.mkdir(parents=True, exist_ok=True)
    write_json(out, {**data, "command": command})
    m = data["machine"]
    lines = [f"# Pipeline benchmark (`{command}`)", "",
             f"Machine: {m.get('platform', '?')}, {m.get('cpu_count', '?')} cores, "
             f"{m.get('memory_gb', '?')} GB; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}"
             ", load average at the end "
             f"{os.getloadavg()[0]:.1f} (other jobs inflate times). Each case runs in a fresh "
             "subprocess; wall time includes Python start-up. Sector rows carry the "
             "full-sheet estimate (DOFs × 360°/angle; solve time × copies^"
             f"{data['time_exponent']}; memory {data['mem_bytes_per_dof']:.3g} B/DOF, both from "
             "`fvkfem bench`).", "",
             "| case | status | DOFs | sector ° | wall s | peak GB | steps | Newton/step "
             "(continuation) | Newton/step (all) | switch its | N | full-sheet DOFs | "
             "full-sheet solve s | full-sheet GB |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]

    def f(v, fmt="{:.3g}"):
        return "" if v is None else (fmt.format(v) if isinstance(v, float) else str(v))

    for r in data["rows"]:
        lines.append("| " + " | ".join([
            r["case"], str(r["status"]), f(r["dofs"]), f(r["sector_deg"]), f(r["wall_s"], "{:.1f}"),
            f(r["peak_rss_gb"], "{:.2f}"), f(r["steps"]), f(r["newton_per_continuation_step"]),
            f(r["newton_per_step_all"]), f(r["branch_switch_iterations"]), f(r["N"]),
            f(r.get("full_sheet_dofs_estimate"), "{:.3g}"),
            f(r.get("full_sheet_solve_s_estimate"), "{:.3g}"),
            f(r.get("full_sheet_memory_gb_estimate"), "{:.2f}")]) + " |")
    lines += ["", "Phase timings [s]:", "",
              "| case | " + " | ".join(["reference", "mesh", "setup", "solve", "analysis",
                                        "output"]) + " |", "|---" * 7 + "|"]
    for r in data["rows"]:
        t = r.get("timings_s") or {}
        lines.append(f"| {r['case']} | " + " | ".join(
            f(t.get(k), "{:.1f}") for k in ("reference", "mesh", "setup", "solve", "analysis",
                                             "output")) + " |")
    md = out.with_suffix(".md")
    atomic_write_text(md, "\n".join(lines) + "\n")
    return [out, md]
