"""Element study: error against the 1D reference vs DOFs and vs wall time.

For every deflection element that works when the study runs (morley, hhj, argyris; an
unavailable one is listed with the reason), on

* the drop scene (``scenes.DropScene``): relative errors of w(0), T_I, T_O (band averages,
  as ``tests/fem/test_vs_axisym.py``) on >= 4 gmsh meshes of the physics-based size field
  (``default_spec`` scaled to target DOF counts);
* the clamped-and-held plate at q a^4/(E t^4) = 100: relative error of w(0) on uniform
  gmsh discs of size h (>= 4 levels).

Wall time = mesh (gmsh) + setup (``FvKProblem``) + Newton (from the flat state); the
Newton part is split into assembly (residual + tangent), factorisation, solve and line
search (its trial residuals / energies). On the plate the mixed HHJ element (a saddle
point: residual line search) stalls from the flat state (measured: 30 iterations,
|R| ~ 2.7e-6 at h = 0.1 and 0.05), so HHJ is load-stepped there (``_solve``); Morley and
Argyris use plain Newton. All runs are in this process, one after another,
after a small warm-up run per element (first-call costs excluded).

With ``ngsolve=True`` the NGSolve anchor (``anchor``) runs in the same process, on the
same plate, right after the fvkfem plate runs.
"""

from __future__ import annotations

import time

from fvkfem.io.results import machine_info
from fvkfem.numerics.context import SolverContext
from fvkfem.numerics.continuation import natural_parameter
from fvkfem.numerics.newton import newton

from . import anchor, report, scenes
from .anchor import markdown as anchor_md
from .scaling import thread_settings

ELEMENTS = ("morley", "hhj", "argyris")

#: drop scene: target DOF counts per level
DROP_LEVELS = (1.5e4, 3e4, 6e4, 1.2e5)
DROP_LEVELS_QUICK = (6e3, 1.2e4, 2.4e4, 4.8e4)
#: plate: mesh sizes h per element (Argyris is far more accurate per DOF)
PLATE_H = {"morley": (0.1, 0.05, 0.025, 0.0125), "hhj": (0.1, 0.05, 0.035, 0.025),
           "argyris": (0.2, 0.1, 0.05, 0.025)}
#: Newton tolerances on the plate: ||R|| <= atol + rtol ||F|| with ||F|| ~ 2.6e-5; fvkfem's
#: HHJ stagnates at ||R|| ~ 5e-13 (roundoff), above the default atol = 1e-13
PLATE_RTOL, PLATE_ATOL = 1e-9, 1e-11
PLATE_H_QUICK = {"morley": (0.2, 0.1, 0.05, 0.035), "hhj": (0.2, 0.1, 0.05, 0.035),
                 "argyris": (0.4, 0.2, 0.1, 0.07)}


def _solve(P, rtol: float = 1e-10, atol: float = 1e-13,
           load_steps: bool = False) -> tuple[object, dict]:
    """Newton from the flat state; with ``load_steps`` ramp the load factor from 0
    (``natural_parameter`` in ``load_factor``, first step 1/64, doubling). Returns
    (result with .x and .iterations, phase totals)."""
    ctx = SolverContext()
    keys = ("assembly", "factor", "solve", "line_search")
    t0 = time.perf_counter()
    if load_steps:
        res = natural_parameter(P, P.initial_state(), ctx, start=0.0, first_step=1 / 64,
                                rtol=rtol, atol=atol)
        tim = {k: sum(r.timings[k] for r in res.newton) for k in keys}
        res.converged = True
    else:
        res = newton(P, P.initial_state(), ctx, rtol=rtol, atol=atol)
        tim = {k: res.timings[k] for k in keys}
    tim["newton"] = time.perf_counter() - t0
    return res, tim


def run_drop(element: str, target_dofs: float, scene=scenes.DropScene()) -> dict:
    ref = scenes.drop_reference(scene)
    r = scenes.drop_refinement_for(target_dofs, scene, element)
    mesh, t_mesh = scenes.build_drop_mesh(scene, r)
    t0 = time.perf_counter()
    P = scenes.drop_problem(mesh, scene, element)
    t_setup = time.perf_counter() - t0
    res, tim = _solve(P)
    q = scenes.drop_quantities(P, res.x)
    tim.update(mesh=t_mesh, setup=t_setup)
    tim["total"] = t_mesh + t_setup + tim["newton"]
    return {"element": element, "refinement": r, "vertices": int(mesh.p.shape[1]),
            "dofs": P.n, "dofs_total": P.Ntot, "newton_iterations": res.iterations,
            "converged": res.converged, "quantities": q,
            "rel_errors": scenes.rel_errors(q, ref), "time_s": tim}


def run_plate(element: str, h: float, scene=scenes.PlateScene(),
              outer_polygon: str = "inscribed") -> dict:
    ref = scenes.plate_reference(scene)
    mesh, t_mesh = scenes.build_plate_mesh(h, outer_polygon)
    t0 = time.perf_counter()
    P = scenes.plate_problem(mesh, scene, element)
    t_setup = time.perf_counter() - t0
    steps = P.saddle_point
    res, tim = _solve(P, rtol=PLATE_RTOL, atol=PLATE_ATOL, load_steps=steps)
    w0 = scenes.w_center(P, res.x)
    tim.update(mesh=t_mesh, setup=t_setup)
    tim["total"] = t_mesh + t_setup + tim["newton"]
    return {"element": element, "h": h, "outer_polygon": outer_polygon,
            "vertices": int(mesh.p.shape[1]), "dofs": P.n,
            "dofs_total": P.Ntot, "newton_iterations": res.iterations,
            "solver": "load stepping (1/64, x2)" if steps else "Newton from flat",
            "converged": res.converged, "w0": w0,
            "rel_error_w0": abs(w0 - ref["w0"]) / abs(ref["w0"]), "time_s": tim}


def _guarded(fn, *a, log=print, **kw) -> dict:
    try:
        return fn(*a, **kw)
    except Exception as exc:   # record and go on: a benchmark reports failures
        log(f"[bench]   FAILED: {type(exc).__name__}: {exc}")
        return {"failed": f"{type(exc).__name__}: {exc}", "args": [str(x) for x in a]}


def _series(run, element: str, sizes, what: str, w0_error, log) -> list[dict]:
    """One element's runs over ``sizes`` (a failure is recorded and the series goes on),
    each logged with its DOFs, w(0) error and time."""
    out = []
    for x in sizes:
        log("[bench] " + what.format(e=element, x=x) + " ...")
        rec = _guarded(run, element, x, log=log)
        rec.setdefault("element", element)
        if "failed" not in rec:
            log(f"[bench]   n = {rec['dofs']}, w0 err {w0_error(rec):.2e}, "
                f"{rec['time_s']['total']:.3g} s")
        out.append(rec)
    return out


def study(quick: bool = False, ngsolve: bool = True, elements=ELEMENTS, log=print,
          levels=None, plate_h=None, ngsolve_h=None, drop_scene: bool = True) -> dict:
    """Run the study (``levels``/``plate_h``/``ngsolve_h`` override the default sizes;
    ``drop_scene=False``: plate (+ anchor) only)."""

    avail, missing = [], {}
    for e in elements:
        ok, why = scenes.element_available(e)
        (avail.append(e) if ok else missing.__setitem__(e, why))
    for e, why in missing.items():
        log(f"[bench] element {e!r} not available: {why}")
    drop_ref, plate_ref = scenes.drop_reference(), scenes.plate_reference()
    levels = levels or (DROP_LEVELS_QUICK if quick else DROP_LEVELS)
    plate_h = plate_h or (PLATE_H_QUICK if quick else PLATE_H)
    drop, plate = [], []
    for e in avail:      # warm-up: imports, first-call caches, PARDISO library loading
        _guarded(run_plate, e, 0.5, log=log)
    for e in avail if drop_scene else ():
        drop += _series(run_drop, e, levels, "drop scene, {e}, ~{x:.3g} DOFs",
                        lambda r: r["rel_errors"]["w0"], log)
    for e in avail:
        plate += _series(run_plate, e, plate_h[e], "clamped-held plate, {e}, h = {x}",
                         lambda r: r["rel_error_w0"], log)
    data = {"benchmark": "elements", "machine": machine_info(), "threads": thread_settings(),
            "elements_available": avail, "elements_missing": missing,
            "drop": {"scene": scenes.DropScene().describe(), "reference": drop_ref,
                     "runs": drop},
            "plate": {"scene": scenes.PlateScene().describe(), "reference": plate_ref,
                      "runs": plate}}
    if ngsolve:
        data["anchor"] = anchor.compare(plate, quick=quick, log=log, hs=ngsolve_h)
    import os
    data["load_average_at_end"] = os.getloadavg()
    return data


# ---------------------------------------------------------------------- report
def write_report(data: dict, out_json, command: str) -> list:
    from pathlib import Path

    out_json = Path(out_json)
    paths = [report.write_json(out_json, data)]
    drop = [r for r in data["drop"]["runs"] if "failed" not in r]
    plate = [r for r in data["plate"]["runs"] if "failed" not in r]
    els = data["elements_available"]
    stem = out_json.with_suffix("")
    series_n, series_t = [], []
    for e in els:
        rr = [r for r in drop if r["element"] == e]
        for k, mk in (("w0", "o-"), ("T_I", "s--"), ("T_O", "^:")):
            series_n.append({"x": [r["dofs"] for r in rr], "y": [r["rel_errors"][k] for r in rr],
                             "label": f"drop {e} {k}", "style": mk})
            series_t.append({"x": [r["time_s"]["total"] for r in rr],
                             "y": [r["rel_errors"][k] for r in rr],
                             "label": f"drop {e} {k}", "style": mk})
        pr = [r for r in plate if r["element"] == e]
        series_n.append({"x": [r["dofs"] for r in pr], "y": [r["rel_error_w0"] for r in pr],
                         "label": f"plate {e} w0", "style": "D-"})
        series_t.append({"x": [r["time_s"]["total"] for r in pr],
                         "y": [r["rel_error_w0"] for r in pr],
                         "label": f"plate {e} w0", "style": "D-"})
    anc = data.get("anchor") or {}
    ng_runs = [r for r in anc.get("ngsolve_runs", []) if "failed" not in r]
    if ng_runs:
        series_n.append({"x": [r["dofs_condensed"] for r in ng_runs],
                         "y": [r["rel_error_w0"] for r in ng_runs],
                         "label": "plate NGSolve HHJ2 w0 (condensed DOFs)", "style": "kx-"})
        series_t.append({"x": [r["time_s"]["total"] for r in ng_runs],
                         "y": [r["rel_error_w0"] for r in ng_runs],
                         "label": "plate NGSolve HHJ2 w0", "style": "kx-"})
    p1 = report.loglog(Path(f"{stem}_error_vs_dofs.png"), series_n, "DOFs (free)",
                       "relative error", "error vs DOFs (drop scene and clamped-held plate)")
    p2 = report.loglog(Path(f"{stem}_error_vs_time.png"), series_t,
                       "wall time [s] (mesh + setup + Newton)", "relative error",
                       "error vs wall time")
    paths += [p1, p2]
    drop_rows = [[r["element"], r["dofs"], r["newton_iterations"], r["rel_errors"]["w0"],
                  r["rel_errors"]["T_I"], r["rel_errors"]["T_O"], r["time_s"]["mesh"],
                  r["time_s"]["setup"], r["time_s"]["assembly"], r["time_s"]["factor"],
                  r["time_s"]["solve"], r["time_s"]["line_search"], r["time_s"]["total"]]
                 for r in drop]
    plate_rows = [[r["element"], r["h"], r["dofs"], r["newton_iterations"], r.get("solver"),
                   r["rel_error_w0"],
                   r["time_s"]["mesh"], r["time_s"]["setup"], r["time_s"]["assembly"],
                   r["time_s"]["factor"], r["time_s"]["solve"], r["time_s"]["line_search"],
                   r["time_s"]["total"]] for r in plate]
    fails = [r for r in data["drop"]["runs"] + data["plate"]["runs"] if "failed" in r]
    missing = "".join(f"\n- `{e}`: not available when this ran ({why})"
                      for e, why in data["elements_missing"].items()) or "\n- none"
    dref, pref = data["drop"]["reference"], data["plate"]["reference"]
    md = f"""# Element study: error vs DOFs and vs wall time

Reproduce: `{command}`

Elements measured: {', '.join(els)}. Not available:{missing}

HHJ on the plate: plain Newton from the flat state stalled (30 iterations, |R| ~ 2.7e-6 at
h = 0.1 and 0.05, in an earlier run of this study), so it is load-stepped (load factor
1/64, 3/64, ... doubling increments; all Newton iterations of all steps counted).

Wall time = mesh (gmsh) + setup (FvKProblem) + Newton; Newton split into assembly
(residual + tangent), factorisation, solve (triangular solves) and line search (trial
residuals/energies). All runs in one process, sequentially, after a warm-up run per element.

## Drop scene

Scene: {data['drop']['scene']}

1D reference (fvkfem.theory.axisym_fvk, rtol 1e-10): w(0) = {dref['w0']:.8e}, band-averaged
N_rr: T_I(0.95) = {dref['T_I']:.8e}, T_O(1.05) = {dref['T_O']:.8e} (band |r - r0| < 0.03, as
tests/fem/test_vs_axisym.py; the reference is the same band average of the 1D N_rr).

{report.table(["element", "free DOFs", "Newton it", "err w(0)", "err T_I", "err T_O", "mesh s",
               "setup s", "assembly s", "factor s", "solve s", "line search s", "total s"],
              drop_rows)}

## Clamped-and-held plate, q a^4/(E t^4) = 100

Scene: {data['plate']['scene']}. 1D reference w(0) = {pref['w0']:.10e} (w0/t =
{pref['w0_over_t']:.5f}, solve_bvp rtol 1e-10: equal to rtol 1e-11 within 2e-14). fvkfem meshes are straight-edged (chords).

{report.table(["element", "h", "free DOFs", "Newton it", "solver", "err w(0)", "mesh s",
               "setup s",
               "assembly s", "factor s", "solve s", "line search s", "total s"], plate_rows)}

![error vs DOFs]({p1.name})
![error vs wall time]({p2.name})
"""
    if fails:
        md += "\nFailed runs:\n" + "\n".join(f"- {r.get('element')} {r.get('args')}: "
                                            f"{r['failed']}" for r in fails) + "\n"
    if anc:
        md += "\n" + anchor_md(anc) + "\n"
    paths.append(report.write_markdown(out_json, md, data))
    return paths
