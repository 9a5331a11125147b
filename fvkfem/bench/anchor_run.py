"""``fvkfem bench --anchor``: fvkfem and NGSolve side by side on both anchor scenes (issue 15).

Scenes: the clamped-and-held plate at q a^4/(E t^4) = 100 (``scenes.PlateScene``) and the
clamped drop scene (``scenes.ClampedDropScene``: centred drop, gamma/Y = 1e-3, theta = 90
deg, eps^-1 = 1e3, R_out = 8 R pre-tensioned at T_pre/Y = 5e-3, then clamped, slope too).
References: the 1D FvK solutions (``scenes.plate_reference``, ``clamped_drop_reference``).
The error is the relative error of w(0); the drop's T_I, T_O errors are reported too.

fvkfem side: every deflection element the registry offers (morley, hhj, argyris), each
over ascending levels (plate: mesh size h, the outer polygon of the circle's area,
``PLATE_POLYGON``; drop: (tolerance, refinement) of the sizing of
``discretization.tolerance``, the calibrated error model with stretched contact-line and
edge layers for HHJ and Argyris, the best sizing a case can ask for (its outer polygon stays
inscribed: at R_out = 8 R the equal-area one moved w(0) by 1e-6 relative); the drop's loads
are those of ``fvkfem run``, the pressure balancing the line force on the chord polygon),
in this process after a warm-up per element; an element's refinement stops once
``MIN_LEVELS`` levels have run and one has an error <= the target (the bracket is found;
NGSolve likewise), and a drop level whose
estimated DOF count exceeds ``MAX_DROP_DOFS`` (the 4 GB budget, ~10 kB per DOF measured)
is skipped. Wall time = mesh (gmsh) + setup (FvKProblem) + Newton, the Newton part split
into assembly / factorisation / solve / line search (``elements._solve``). The best
fvkfem setting is the element with the least time to the target.

NGSolve side (``ngsolve_plate``, ``ngsolve_drop``): HHJ order 2, curved, condensed,
every level in a fresh subprocess (``anchor`` module docstring: why).

Time to the target (``anchor.time_to_target``): log-log interpolation of (time, error)
between the last level above the target and the next one (the time from which the levels
stay below it). Ratio = fvkfem best / NGSolve per scene.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

from fvkfem.geometry import Circle, Disc, estimate
from fvkfem.io.results import machine_info

from . import anchor, elements, ngsolve_drop, ngsolve_fvk, ngsolve_plate, report, scenes
from .scaling import thread_settings

TARGET = 1e-4
ELEMENTS = ("morley", "hhj", "argyris")
#: fvkfem levels per element, ascending resolution (Morley on the plate: err ~ h^1.8,
#: 1.6e-3 at h = 0.035 in elements.md, 1e-4 would need ~8e5 DOFs: measured for the curve)
PLATE_H = {"morley": (0.1, 0.05, 0.035), "hhj": (0.1, 0.05, 0.035),
           "argyris": (0.1, 0.05, 0.035, 0.025, 0.0175)}
#: drop levels (discretization.tolerance, refinement), ascending resolution; before
#: 2026-12-18 (session 15) the levels were refinements of the fixed sizing rules without
#: the pressure balance (validation/benchmarks/anchor.md of that date: none reached 1e-4)
DROP_LEVELS = {"morley": ((1e-2, 1.0), (3e-3, 1.0), (1e-3, 1.0)),
               "hhj": ((1e-2, 1.0), (3e-3, 1.0), (1e-3, 1.0), (3e-4, 1.0)),
               "argyris": ((1e-2, 1.0), (3e-3, 1.0), (1e-3, 1.0), (3e-4, 1.0))}
#: NGSolve line sizes, ascending resolution
NGSOLVE_PLATE_H = (0.3, 0.2, 0.1, 0.07)
NGSOLVE_DROP_H = (0.16, 0.12, 0.08, 0.05)
#: every side runs at least this many levels, then stops at the first error <= target
MIN_LEVELS = 3
#: tiny levels (``--anchor --quick``, the smoke test): not a measurement
QUICK = {"plate_h": {"morley": (0.4, 0.3, 0.2), "hhj": (0.4, 0.3, 0.2),
                     "argyris": (0.4, 0.3, 0.2)},
         "drop_levels": {e: ((1e-2, 0.2), (1e-2, 0.3), (1e-2, 0.4))
                         for e in ("morley", "hhj", "argyris")},
         "ngsolve_plate_h": (0.5, 0.4, 0.3), "ngsolve_drop_h": (0.16, 0.12, 0.08)}
#: drop levels above this estimated DOF count are skipped (fvkfem at refinement 0.5:
#: 329 k DOFs, 3.4 GB peak, issue 15; the run of 2026-12-18 peaked at 3.4 GB with HHJ at
#: 234 k DOFs, tolerance 1e-3, and skipped Morley at 1e-3 (578 k estimated) and HHJ at
#: 3e-4 (389 k))
MAX_DROP_DOFS = 3.5e5


# ------------------------------------------------------------------ fvkfem side
def run_clamped_drop(element: str, level: tuple[float, float],
                     scene: scenes.ClampedDropScene = scenes.ClampedDropScene()) -> dict:
    """One fvkfem level (tolerance, refinement) of the clamped drop scene."""
    ref = scenes.clamped_drop_reference(scene)
    tolerance, refinement = level
    mesh, t_mesh = scenes.build_clamped_drop_mesh(scene, refinement, tolerance=tolerance,
                                                  element=element)
    t0 = time.perf_counter()
    P = scenes.clamped_drop_problem(mesh, scene, element)
    t_setup = time.perf_counter() - t0
    res, tim = elements._solve(P)
    q = scenes.drop_quantities(P, res.x)
    tim.update(mesh=t_mesh, setup=t_setup)
    tim["total"] = t_mesh + t_setup + tim["newton"]
    err = scenes.rel_errors(q, ref)
    return {"element": element, "tolerance": tolerance, "refinement": refinement,
            "vertices": int(mesh.p.shape[1]),
            "dofs": P.n, "newton_iterations": res.iterations, "converged": res.converged,
            "quantities": q, "rel_errors": err, "error": err["w0"], "time_s": tim}


#: the plate's outer polygon (``discretization.outer_polygon``): equal_area, the better
#: setting (fvkfem.geometry.polygon; the inscribed polygon's O(h^2) domain error was what
#: limited Argyris in the run before 2026-12-18)
PLATE_POLYGON = "equal_area"


def run_plate(element: str, h: float) -> dict:
    rec = elements.run_plate(element, h, outer_polygon=PLATE_POLYGON)
    rec["error"] = rec["rel_error_w0"]
    return rec


def estimated_drop_dofs(element: str, level: tuple[float, float],
                        scene: scenes.ClampedDropScene = scenes.ClampedDropScene()) -> int:
    g = Disc(R_out=scene.rho, circles=[Circle((0.0, 0.0), 1.0)])
    tolerance, refinement = level
    spec = scenes.clamped_drop_spec(scene, refinement, tolerance=tolerance, element=element)
    return int(estimate(g, spec).dofs(w="p2" if element == "hhj" else element))


def _levels(run, element: str, levels, target: float, log, skip=None) -> list[dict]:
    """Ascending levels of one element until ``MIN_LEVELS`` have run and one has an error
    <= target (a failed level is recorded and the next one tried)."""
    out = []
    for lv in levels:
        why = skip(element, lv) if skip else None
        if why:
            log(f"[anchor]   {element} level {lv}: skipped ({why})")
            out.append({"element": element, "level": lv, "skipped": why})
            continue
        log(f"[anchor]   fvkfem {element}, level {lv} ...")
        rec = elements._guarded(run, element, lv, log=log)
        rec.update(element=element, level=lv)
        if "failed" not in rec and not rec["converged"]:
            rec["failed"] = f"Newton did not converge ({rec['newton_iterations']} iterations)"
        out.append(rec)
        if "failed" in rec:
            log(f"[anchor]     {rec['failed']}")
            continue
        log(f"[anchor]     n = {rec['dofs']}, err w(0) {rec['error']:.2e}, "
            f"{rec['time_s']['total']:.3g} s")
        if _done(out, target):
            break
    return out


def _drop_skip(element: str, level: tuple[float, float]) -> str | None:
    n = estimated_drop_dofs(element, level)
    return f"estimated {n} DOFs > {MAX_DROP_DOFS:.3g} (4 GB budget)" if n > MAX_DROP_DOFS \
        else None


def fvkfem_side(scene: str, elements_: tuple, levels: dict, target: float, log) -> dict:
    """All elements on one scene; per element its runs and its time to the target."""
    run = run_plate if scene == "plate" else run_clamped_drop
    skip = None if scene == "plate" else _drop_skip
    per = {}
    for e in (e for e in elements_ if e in levels):
        elements._guarded(run, e, levels[e][0], log=log)     # warm-up (first-call costs)
        runs = _levels(run, e, levels[e], target, log, skip)
        per[e] = {"runs": runs}
    return {"per_element": per}


def _done(runs: list[dict], target: float) -> bool:
    ok = _ok(runs)
    return len(ok) >= MIN_LEVELS and ok[-1]["error"] <= target


def _ok(runs: list[dict]) -> list[dict]:
    return [r for r in runs if "failed" not in r and "skipped" not in r]


# ------------------------------------------------------------------ NGSolve side
def ngsolve_side(scene: str, hs, ref: dict, target: float, log) -> dict:
    """NGSolve levels (fresh subprocesses) of one scene and its time to the target."""
    ok, info = ngsolve_fvk.available()
    if not ok:
        return {"available": False, "reason": info}
    solve = ngsolve_plate.solve_in_subprocess if scene == "plate" else \
        ngsolve_drop.solve_in_subprocess
    runs = []
    for h in hs:
        log(f"[anchor]   NGSolve HHJ2, h = {h} ...")
        try:
            r = solve(h)
        except Exception as exc:    # record and go on: a benchmark reports failures
            log(f"[anchor]     FAILED: {exc}")
            runs.append({"h": h, "failed": f"{type(exc).__name__}: {exc}"})
            continue
        if not r["converged"]:
            why = f"Newton did not converge ({r['newton_iterations']} iterations)"
            log(f"[anchor]     {why}")
            runs.append({"h": h, "failed": why, "time_s": r["time_s"]})
            continue
        r["rel_errors"] = {k: abs(r[k] - ref[k]) / abs(ref[k])
                           for k in ("w0", "T_I", "T_O") if k in r}
        r["error"] = r["rel_errors"]["w0"]
        log(f"[anchor]     {r['dofs_condensed']} condensed DOFs, err w(0) {r['error']:.2e}, "
            f"{r['time_s']['total']:.3g} s")
        runs.append(r)
        if _done(runs, target):
            break
    return {"available": True, "version": info, "runs": runs}


# ------------------------------------------------------------------ the study
def study(log=print, target: float = TARGET, elements_: tuple = ELEMENTS,
          plate_h: dict | None = None, drop_levels: dict | None = None,
          ngsolve_plate_h=NGSOLVE_PLATE_H, ngsolve_drop_h=NGSOLVE_DROP_H,
          ngsolve: bool = True) -> dict:
    """Both scenes, both codes (module docstring); the level tables can be overridden."""
    avail, missing = [], {}
    for e in elements_:
        ok, why = scenes.element_available(e)
        (avail.append(e) if ok else missing.__setitem__(e, why))
    plate_h = plate_h or PLATE_H
    drop_levels = drop_levels or DROP_LEVELS
    refs = {"plate": scenes.plate_reference(), "drop": scenes.clamped_drop_reference()}
    data = {"benchmark": "anchor", "target_error": target, "machine": machine_info(),
            "threads": thread_settings(), "elements_available": avail,
            "elements_missing": missing, "scenes": {}}
    for name, levels, hs, desc in (
            ("plate", plate_h, ngsolve_plate_h, scenes.PlateScene().describe()),
            ("drop", drop_levels, ngsolve_drop_h, scenes.ClampedDropScene().describe())):
        log(f"[anchor] scene {name}: fvkfem ...")
        fv = fvkfem_side(name, tuple(avail), levels, target, log)
        log(f"[anchor] scene {name}: NGSolve ...")
        ng = ngsolve_side(name, hs, refs[name], target, log) if ngsolve else \
            {"available": False, "reason": "not run (--no-ngsolve)"}
        data["scenes"][name] = {"scene": desc, "reference": refs[name], "fvkfem": fv,
                                "ngsolve": ng}
    data["load_average_at_end"] = os.getloadavg()
    return summarise(data)


def summarise(data: dict) -> dict:
    """Times to the target (``anchor.time_to_target``) of every element and of NGSolve,
    the best fvkfem element and the ratio per scene, from the runs in ``data``."""
    tgt = data["target_error"]
    for sc in data["scenes"].values():
        fv, ng = sc["fvkfem"], sc["ngsolve"]
        for v in fv["per_element"].values():
            v["time_to_target"] = anchor.time_to_target(_ok(v["runs"]), tgt)
        reached = {e: v["time_to_target"]["time_s"] for e, v in fv["per_element"].items()
                   if v["time_to_target"]["time_s"] is not None}
        fv["best_element"] = min(reached, key=reached.get) if reached else None
        if ng.get("available"):
            ng["time_to_target"] = anchor.time_to_target(_ok(ng["runs"]), tgt)
        sc["ratio"] = _ratio(fv, ng)
    return data


def _ratio(fv: dict, ng: dict) -> dict:
    """fvkfem's best time to the target over NGSolve's (None where either is missing)."""
    b = fv["best_element"]
    tf = fv["per_element"][b]["time_to_target"]["time_s"] if b else None
    tn = ng.get("time_to_target", {}).get("time_s") if ng.get("available") else None
    return {"fvkfem_element": b, "fvkfem_s": tf, "ngsolve_s": tn,
            "ratio": tf / tn if tf is not None and tn else None}


# ------------------------------------------------------------------ report
def write_report(data: dict, out_json, command: str) -> list[Path]:
    out_json = Path(out_json)
    data["command"] = command
    paths = [report.write_json(out_json, data)]
    series = []
    marks = {"morley": "o-", "hhj": "s-", "argyris": "^-"}
    for name, sc in data["scenes"].items():
        for e, v in sc["fvkfem"]["per_element"].items():
            rr = _ok(v["runs"])
            series.append({"x": [r["time_s"]["total"] for r in rr],
                           "y": [r["error"] for r in rr], "label": f"{name}: fvkfem {e}",
                           "style": marks.get(e, "o-") if name == "plate" else
                           marks.get(e, "o-").replace("-", "--")})
        rr = _ok(sc["ngsolve"].get("runs", []))
        if rr:
            series.append({"x": [r["time_s"]["total"] for r in rr],
                           "y": [r["error"] for r in rr], "label": f"{name}: NGSolve HHJ2",
                           "style": "kx-" if name == "plate" else "kD--"})
    ts = [t for sr in series for t in sr["x"] if t > 0]
    if ts:
        series.append({"x": [min(ts), max(ts)], "y": [data["target_error"]] * 2,
                       "label": "target", "style": "k:"})
    png = report.loglog(out_json.with_name(out_json.stem + "_error_vs_time.png"), series,
                        "wall time [s] (mesh + setup + Newton)", "relative error of w(0)",
                        f"anchor: error vs wall time (target {data['target_error']:g})")
    paths.append(png)
    paths.append(report.write_markdown(out_json, markdown(data, png.name), data))
    return paths


def _label(level) -> str:
    """A level as printed: h (plate) or 'tol T' / 'tol T, refinement r' (drop)."""
    if isinstance(level, (tuple, list)):
        tol, ref = level
        return f"tol {tol:g}" + ("" if ref == 1.0 else f", refinement {ref:g}")
    return f"{level:g}" if isinstance(level, float) else str(level)


def _split(t: dict) -> str:
    """fvkfem's wall time split in per cent of its total."""
    return ", ".join(f"{k} {100 * t[k] / t['total']:.0f} %" for k in
                     ("mesh", "setup", "assembly", "factor", "solve", "line_search"))


def gap(sc: dict) -> str:
    """Why fvkfem is slower, from the measurements: DOFs and the split of its time at the
    finer bracketing level of its best element against NGSolve's."""
    ra, fv, ng = sc["ratio"], sc["fvkfem"], sc["ngsolve"]
    if ra["fvkfem_s"] is None and ra["ngsolve_s"] is not None:
        best = min((r for v in fv["per_element"].values() for r in _ok(v["runs"])),
                   key=lambda r: r["error"], default=None)
        if best is None:
            return "\nNo fvkfem level ran.\n"
        t = best["time_s"]
        return (f"\nfvkfem did not reach the target within its levels (drop levels capped "
                f"at {MAX_DROP_DOFS:.3g} estimated DOFs, the 4 GB budget). Its least error: "
                f"{best['element']} at level {_label(best['level'])}, {best['dofs']} DOFs, error "
                f"{report.fmt(best['error'])}, {report.fmt(t['total'])} s ({_split(t)}); NGSolve "
                f"reached it in {report.fmt(ra['ngsolve_s'])} s, so the ratio is above "
                f"{report.fmt(t['total'] / ra['ngsolve_s'])}.\n")
    if ra["ratio"] is None or ra["ratio"] <= 1.0:
        return ""
    tf = fv["per_element"][ra["fvkfem_element"]]
    f = _ok(tf["runs"])[tf["time_to_target"]["levels"][-1]]
    n = _ok(ng["runs"])[ng["time_to_target"]["levels"][-1]]
    t = f["time_s"]
    return (f"\nThe gap ({report.fmt(ra['ratio'])}x): at the level that reaches the target "
            f"fvkfem ({ra['fvkfem_element']}) solves {f['dofs']} DOFs in "
            f"{f['newton_iterations']} Newton iterations, {report.fmt(t['total'])} s "
            f"({_split(t)}); NGSolve {n['dofs_condensed']} condensed DOFs in "
            f"{n['newton_iterations']} iterations, {report.fmt(n['time_s']['total'])} s "
            f"(mesh {report.fmt(n['time_s']['mesh'])} s, Newton "
            f"{report.fmt(n['time_s']['newton'])} s). DOF ratio "
            f"{report.fmt(f['dofs'] / n['dofs_condensed'])}.\n")


def _ttt(t: dict) -> str:
    if t["time_s"] is None:
        return t["how"]
    return f"{report.fmt(t['time_s'])} s ({t['how']})"


def markdown(data: dict, png: str) -> str:
    tgt = data["target_error"]
    ratio_rows, sections = [], []
    for name, sc in data["scenes"].items():
        fv, ng, ra = sc["fvkfem"], sc["ngsolve"], sc["ratio"]
        ratio_rows.append([name, ra["fvkfem_element"] or "none reached", ra["fvkfem_s"],
                           ra["ngsolve_s"], ra["ratio"]])
        rows = []
        for e, v in fv["per_element"].items():
            for r in v["runs"]:
                if "skipped" in r or "failed" in r:
                    rows.append([e, _label(r["level"])] + [None] * 11
                                + [r.get("skipped") or r.get("failed")])
                    continue
                t = r["time_s"]
                rows.append([e, _label(r["level"]), r["dofs"], r["newton_iterations"], r["error"],
                             r.get("rel_errors", {}).get("T_I"), t["mesh"], t["setup"],
                             t["assembly"], t["factor"], t["solve"], t["line_search"],
                             t["total"], ""])
        tt = [[e, _ttt(v["time_to_target"])] for e, v in fv["per_element"].items()]
        if ng.get("available"):
            ell = sc["reference"].get("ell_star")
            ngrows = [[r["h"], r["h"] / ell if ell else None] +
                      ([None] * 6 + [r.get("failed")] if "failed" in r else
                       [r["elements"], r["dofs_condensed"], r["newton_iterations"], r["error"],
                        r.get("rel_errors", {}).get("T_I"), r["time_s"]["total"],
                        r.get("peak_rss_gb")]) for r in ng["runs"]]
            ngtxt = (f"NGSolve {ng['version']}, "
                     f"{ngsolve_fvk.discretisation(2)}, each level in a fresh subprocess:\n\n"
                     + report.table(["h", "h / l*", "elements", "DOFs after condensation",
                                     "Newton it", "err w(0)", "err T_I", "total s",
                                     "peak GB / failure"], ngrows)
                     + f"\n\nNGSolve time to {tgt:g}: {_ttt(ng['time_to_target'])}\n")
            tt.append(["NGSolve HHJ2", _ttt(ng["time_to_target"])])
        else:
            ngtxt = f"NGSolve not run: {ng.get('reason')}\n"
        ref = sc["reference"]
        refline = (f"w(0) = {ref['w0']:.8e}" + (f" (= {ref['w0_m']:.6e} m for R = 1 mm), "
                                                f"T_I(0.95) = {ref['T_I']:.8e}"
                                                if "w0_m" in ref else ""))
        sections.append(f"""## {name}

Scene: {sc['scene']}

1D reference (fvkfem.theory.axisym_fvk, rtol 1e-10): {refline}

fvkfem levels ({"plate: level = h, outer polygon " + PLATE_POLYGON if name == "plate" else "drop: level = (discretization.tolerance, refinement), the calibrated sizing; the drop's pressure balances the line force on the chord polygon, as in fvkfem run"}):

{report.table(["element", "level", "free DOFs", "Newton it", "err w(0)", "err T_I",
               "mesh s", "setup s", "assembly s", "factor s", "solve s", "line search s",
               "total s", "note"], rows)}

{ngtxt}
Time to reach {tgt:g} relative error in w(0):

{report.table(["code", "time to target"], tt)}
{gap(sc)}""")
    return f"""# Anchor: fvkfem and NGSolve side by side (issue 15, item 4)

Reproduce: `{data['command']}`

Error = relative error of w(0) against the 1D reference. Time to the target: log-log
interpolation of (time, error) between the last level above {tgt:g} and the next one, i.e.
the time from which the levels stay below it (per element; the best fvkfem element is the
one with the least time; "upper bound": already the coarsest level was below it). Both codes
ran in this one job (load average at its end below): ratios within this run are
meaningful, absolute times depend on the machine's load.

{"".join(f"Note: {n}{chr(10)}{chr(10)}" for n in data.get("notes", []))}## Ratio per scene (fvkfem best / NGSolve, time to {tgt:g})

{report.table(["scene", "fvkfem best element", "fvkfem s", "NGSolve s", "ratio"], ratio_rows)}

![error vs wall time]({png})

{chr(10).join(sections)}
"""
