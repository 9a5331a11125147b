"""``fvkfem run``: case -> scene -> reference -> mesh -> solve path -> analyse -> write.

Only what the scene needs is done: no drop, no contact-line terms; ``model.axisymmetric``
-> the 1D full FvK solver; no continuation section -> a single solve; stability analysis
only when the scene asks for it. Every phase is timed and logged; ``summary.json`` is
rewritten after each phase, so a failed or interrupted run keeps what it computed
(``converged: false`` with the reason) and the CLI exits with status 3.

Continuation (the case's ``continuation`` section): ``bendability`` ->
:func:`fvkfem.workflow.paths.bendability_path` (log steps in ε⁻¹, onset detection, branch
switch, wrinkle number tracked); ``pretension`` | ``pressure`` ->
:func:`fvkfem.workflow.paths.load_path` (pseudo-arclength in the load: folds are passed
and reported as events; the tangent's inertia at every point when the scene asks for
stability); the path (parameter, energy, max |w|, centre deflection, Newton iterations,
negative eigenvalues) goes to the summary and to ``continuation.png``. A load path is
evaluated at its ``stop`` value: reference, mesh and summary refer to the end of the path.

Checkpoints: every converged continuation step is written to DIR/checkpoints/
(``step_XXXX.npz``: the state and the predictor's extra vectors; ``manifest.json``: the
case, the mesh key and fingerprint, the path and events so far, and the path state to
continue from). ``resume=True`` (``fvkfem run --resume``) continues an interrupted run
from its last checkpoint with the same result as an uninterrupted one; a checkpoint of
another case (any key) or mesh (discretization, ``--refinement``) is refused with an
InputError naming what differs, and the interrupted run's files are left as they were.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from fvkfem.case.loader import load_case, validity_warnings
from fvkfem.case.scene import Scene
from fvkfem.errors import FvkError, InputError, NumericalError
from fvkfem.io.results import RunRecord, atomic_write_text, save_npz, write_json
from fvkfem.workflow import build


class _CheckpointMismatch(InputError):
    """``--resume`` with a checkpoint of another case or mesh (exit status 2)."""


def run(case_path: Path, out_dir: Path | None = None, *, verbose: bool = True,
        refinement: float | None = None, allow_coarse: bool = False,
        resume: bool = False) -> dict[str, Any]:
    """Run a case; returns the summary. Raises InputError before any computation.

    ``allow_coarse``: a mesh too coarse for the predicted wrinkles is run anyway, with a
    diagnostic saying the wrinkle number is then set by the mesh (smoke tests, quick looks).
    ``resume``: continue from DIR/checkpoints (see the module docstring); without a
    checkpoint the run starts from the beginning (said in the diagnostics).
    """
    case = load_case(case_path)
    out_dir = Path(out_dir) if out_dir is not None else Path("results") / case.name
    ckpt = _Checkpoints(out_dir, case)
    backup: dict[str, str] = {}
    if resume:
        ckpt.load()                    # a checkpoint of another case: InputError, no write
        backup = _read_outputs(out_dir)
    else:
        ckpt.clear()                   # a fresh run: stale checkpoints must not be resumed
    case_eval = _case_at_stop(case)
    scene = Scene.from_case(case_eval)
    rec = RunRecord(out_dir, name=case.name, verbose=verbose)
    if backup.get("run.log"):
        with open(rec.out_dir / "run.log", "w", encoding="utf-8") as fh:
            fh.write(backup["run.log"] + "---- resumed ----\n")
    rec.update(case=json.loads(case.model_dump_json()), scene=scene.to_dict())
    if resume:
        if ckpt.resumed is None:
            rec.diagnose(f"resume: no checkpoint in {ckpt.dir}; the run starts from the "
                         "beginning")
        else:
            rec.log(f"resume: from checkpoint step {ckpt.resumed['index']} of {ckpt.dir}")
            rec.update(resumed={"from_step": ckpt.resumed["index"],
                                "checkpoint": str(ckpt.dir)})
    if case_eval is not case:
        c = case.continuation
        rec.diagnose(f"continuation: the path ends at {c.parameter} = {c.stop:g}, not at the "
                     f"case's value; the reference and the summary refer to the end value")
    for w in validity_warnings(case):
        rec.diagnose(f"validity: {w}")
    try:
        _run(case_eval, scene, rec, refinement, allow_coarse, ckpt)
    except _CheckpointMismatch:
        _restore_outputs(out_dir, backup)   # leave the interrupted run's files as they were
        raise
    except KeyboardInterrupt:
        rec.finish("interrupted", "interrupted by the user (KeyboardInterrupt); the summary "
                                  "and checkpoints hold what was computed (continue with "
                                  "--resume)")
        raise NumericalError("run interrupted") from None
    except NumericalError as exc:
        rec.finish("failed", f"{type(exc).__name__}: {exc}")
        raise
    except FvkError as exc:
        rec.finish("failed", f"{type(exc).__name__}: {exc}")
        raise
    except Exception as exc:  # a bug: keep the record, then let the traceback through
        rec.finish("failed", f"internal error (please report): {type(exc).__name__}: {exc}")
        raise
    return rec.finish("ok")


# ------------------------------------------------------------------------------ phases
def _run(case, scene: Scene, rec: RunRecord, refinement: float | None,
         allow_coarse: bool = False, ckpt: "_Checkpoints | None" = None) -> None:
    with rec.phase("reference"):
        ref = build.reference_predictions(case, scene)
        for d in ref.diagnostics:
            rec.diagnose(d)
        rec.update(theory=ref.theory)
    if scene.use_axisymmetric_1d:
        _run_1d(case, scene, rec, ref)
        return
    _run_2d(case, scene, rec, ref, refinement, allow_coarse, ckpt)


def _run_1d(case, scene, rec: RunRecord, ref) -> None:
    """The axisymmetric model: the 1D full FvK solution is the answer."""
    sol = ref.axisym
    if sol is None:
        raise NumericalError("the 1D axisymmetric FvK solve failed: " + "; ".join(ref.diagnostics))
    rec.update(converged=bool(sol.converged), dofs=int(sol.nodes) * 10,
               newton_iterations=int(sol.iterations), center_deflection=sol.center_deflection,
               T_I=sol.T_I if scene.has_drops else None, T_O=sol.T_O if scene.has_drops else None,
               phi=sol.phi, phi_method="1D: outer slopes extrapolated to the contact line "
               "(force balance), see fvkfem.theory.axisym_fvk", wrinkles=None,
               model="axisymmetric 1D full FvK (solve_bvp)")
    for d in sol.diagnostics:
        rec.diagnose(d)
    fs = ref.theory.get("fourier_stability")
    if fs and fs.get("stable") is False:
        rec.diagnose(f"stability: the axisymmetric state is UNSTABLE to wrinkling (per-m 1D "
                     f"Fourier analysis: critical m = {fs.get('critical_m')}, lambda_min = "
                     f"{fs.get('lambda_min_critical'):.3g}); this 1D answer is the unstable "
                     "axisymmetric branch, run the 2D model for the wrinkled state")
    save_npz(rec.out_dir / "profiles_1d.npz", r=sol.r, w=sol.w, u=sol.u, N_rr=sol.N_rr,
             N_tt=sol.N_tt, dw=sol.dw)
    if case.output.pictures:
        with rec.phase("pictures"):
            _plot_1d(rec.out_dir, sol, scene)


def _plot_1d(out: Path, sol, scene) -> None:
    try:
        from fvkfem.io.plots import plot_profiles
    except ImportError:  # pragma: no cover
        return
    r = sol.r / scene.length_scale
    plot_profiles(out / "stress_profiles.png", r, {"sigma_rr": sol.N_rr, "sigma_tt": sol.N_tt},
                  xlabel="r / L", ylabel="stress [N/m]")
    plot_profiles(out / "deflection.png", r, {"w [m]": sol.w}, xlabel="r / L",
                  ylabel="deflection [m]")


def _run_2d(case, scene, rec: RunRecord, ref, refinement, allow_coarse: bool = False,
            ckpt: "_Checkpoints | None" = None) -> None:
    from fvkfem.geometry import build_mesh, check_mesh, geometry_from_scene
    from fvkfem.workflow import paths

    cont = scene.continuation
    param = cont.get("parameter") if cont else None
    eps_target = scene.bendability
    eps_end = eps_target
    if param == "bendability":
        eps_end = float(cont.get("stop") or eps_target)
    ckpt = ckpt if ckpt is not None else _Checkpoints(rec.out_dir, case)
    with rec.phase("mesh"):
        sector = build.sector_angle(scene, ref)
        geom = geometry_from_scene(scene, sector_angle_deg=sector)
        spec, N = build.mesh_spec(case, scene, ref, refinement=refinement,
                                  eps_inv=eps_end if scene.bendability else None)
        center = tuple(scene.drops_nd[0].center) if scene.drops_nd else (0.0, 0.0)
        if ref.L_I is not None and N:
            from fvkfem.errors import ResolutionError

            try:
                check_mesh(spec, geom, N=N, L_I=ref.L_I, L_O=ref.L_O, center=center,
                           max_vertices=2_000_000)
            except ResolutionError as exc:
                if not allow_coarse or "too coarse" not in str(exc):
                    raise
                rec.diagnose(f"resolution: {exc} -- run anyway (--allow-coarse): the wrinkle "
                             "number and amplitude of this run are not trustworthy")
        bundle = build_mesh(geom, spec, length_scale=scene.length_scale)
        rec.update(mesh=bundle.summary(), sector_deg=sector)
        rec.log(f"mesh: {bundle.mesh.p.shape[1]} vertices, {bundle.mesh.t.shape[1]} triangles"
                + (f", sector {sector:g} deg" if sector else ""))
    with rec.phase("setup"):
        D0 = None
        if param == "bendability":
            D0 = build.bending_nd(scene, float(cont["start"]))
        pcase, pscene = case, scene
        if param == "pressure" and not scene.pressure:
            # a path that ends at zero pressure: build the load with the start value
            pcase = _case_at(case, "pressure", float(cont["start"]))
            pscene = Scene.from_case(pcase)
        P = build.make_problem(pcase, pscene, bundle.mesh, D=D0,
                               periodic=getattr(bundle, "periodic", None))
        rec.update(dofs=int(P.n), element=case.discretization.element)
        if param is not None:
            ckpt.bind(bundle.key, _mesh_fingerprint(bundle.mesh), int(P.n))
    steps: list = []
    events: list[dict] = []
    with rec.phase("solve"):
        if param == "bendability":
            x, steps = _solve_bendability(P, scene, ref, rec, ckpt, center, sector, D0,
                                          eps_end, paths)
        elif param in ("pressure", "pretension"):
            x = _solve_load(P, scene, ref, rec, ckpt, center, paths)
            events = list(rec.summary.get("events") or [])
        else:
            x = _initial_state(P, scene, ref, rec)
            res = paths.equilibrium(P, x, log=rec.log)
            x = res.x
            rec.update(newton_iterations=res.iterations)
        if param != "bendability" and scene.needs_stability:
            # label the modes on circles through the predicted wrinkled zone, or (no zone
            # predicted: a taut sheet, asked to be checked) around the drop / inner edge
            r_in = scene.inner_radius_nd or 0.0
            zone_lo = ref.L_I if ref.L_I is not None else max(1.0, r_in)
            zone_hi = ref.L_O if ref.L_O is not None else 2.0 * max(1.0, r_in)
            room = scene.outer_radius_nd - float(np.hypot(*center))  # circles stay on the sheet
            r_hi = min(zone_hi, 0.95 * room)
            r_lo = min(max(0.8 * zone_lo, 1.02 * r_in), 0.8 * r_hi)
            st = paths.stability(P, x, center=center, radii=np.linspace(r_lo, max(r_hi, 1.01 * r_lo), 5),
                                 preferred_m=_sector_m(sector))
            rec.update(stability=st.to_dict())
            if not st.stable:
                amp = paths.default_switch_amplitude(P, x, scene)
                x, r2, info = paths.branch_switch(P, x, st.switch_mode(_sector_m(sector)),
                                                  amplitude=amp, log=rec.log)
                events.append({"event": "onset", **info})
                rec.update(events=_clean(events))
        rec.update(converged=True)
    with rec.phase("analysis"):
        from fvkfem.workflow.analyse import analyse_state

        summary = analyse_state(P, x, case, scene, ref, rec)
        rec.update(**summary)
    if case.output.fields or case.output.pictures:
        with rec.phase("output"):
            from fvkfem.workflow.output import write_outputs

            write_outputs(P, x, case, scene, ref, rec, steps)
            if param in ("pressure", "pretension") and case.output.pictures:
                _plot_load_path(rec, case, scene)


def _initial_state(P, scene, ref, rec, axisym=None) -> np.ndarray:
    """Newton start: the 1D axisymmetric solution projected (``axisym()`` gives it; default
    the reference one) when the scene is axisymmetric, else the flat pre-strained sheet."""
    x = P.initial_state()
    if scene.is_axisymmetric and not scene.is_annulus:
        try:
            sol0 = axisym() if axisym is not None else ref.axisym
            if sol0 is not None:
                x = build.initial_from_axisym(P, sol0, scene)
                rec.log("initial state: the 1D axisymmetric solution, projected")
        except FvkError as exc:
            rec.diagnose(f"no 1D initial state ({exc}); starting from the flat sheet")
    return x


# ------------------------------------------------------------------------------ paths
def _solve_bendability(P, scene, ref, rec, ckpt, center, sector, D0, eps_end, paths):
    """Continuation in ε⁻¹ (checkpointed; resumed from ``ckpt.resumed`` if set)."""
    cont = scene.continuation
    resume = None
    if ckpt.resumed is not None:
        st, arr = ckpt.resumed["state"], ckpt.resumed["arrays"]
        resume = paths.PathResume(
            float(st["s"]), float(st["h"]), st["branch"], arr.get("x_prev"),
            None if st["s_prev"] is None else float(st["s_prev"]), int(st["iterations"]),
            st["method"], None if st["inertia"] is None else tuple(st["inertia"]))
        x = ckpt.resumed["x"]
        ckpt.skip = 1          # the path's first step repeats the checkpointed one
        eps_start = 10.0 ** resume.s
    else:
        from fvkfem.analysis.axisymmetric import axisym_problem
        from fvkfem.theory.axisym_fvk import solve_axisym_fvk

        B0 = D0 * scene.Y * scene.length_scale**2
        x = _initial_state(P, scene, ref, rec, axisym=lambda: solve_axisym_fvk(
            axisym_problem(scene, bending_modulus=B0)))
        res = paths.equilibrium(P, x, log=rec.log)
        x = res.x
        rec.update(newton_iterations=res.iterations)
        eps_start = float(cont["start"])
    r_lo = max(0.5 * (ref.L_I or 0.8), 1.02 * (scene.inner_radius_nd or 0.0))
    r_hi = min(1.2 * (ref.L_O or 2.0), 0.95 * scene.outer_radius_nd)
    pending: dict[str, Any] = {}

    def on_step(step, xs):
        pending.update(step=step.to_dict(), x=xs)

    def on_state(state, events):
        ckpt.record(pending["step"], pending["x"],
                    {"kind": "bendability", "s": state.s, "h": state.h, "branch": state.branch,
                     "s_prev": state.s_prev, "iterations": state.iterations,
                     "method": state.method,
                     "inertia": None if state.inertia is None else list(state.inertia)},
                    {"x_prev": state.x_prev}, events)

    x, _, new_events = paths.bendability_path(
        P, x, eps_start, eps_end, lambda e: build.bending_nd(scene, e),
        center=center, radii=(r_lo, r_hi), monitor_stability=scene.needs_stability,
        log=rec.log, on_step=on_step, on_state=on_state, resume=resume,
        preferred_m=_sector_m(sector))
    steps = list(ckpt.steps)
    events = ckpt.prior_events + _clean(new_events)
    if any(e.get("event") == "onset" for e in events) and not any(
            e.get("event") == "energy gain" for e in events):
        events.append(_energy_gain(P, x, scene, ref, rec, eps_end, paths))
    iters = [s["iterations"] for s in steps]
    rec.update(newton_iterations=int(np.sum(iters)),
               newton_iterations_per_step=float(np.mean(iters)),
               path=steps, events=events)
    return x, [paths.PathStep(**d) for d in steps]


def _energy_gain(P, x, scene, ref, rec, eps_end: float, paths) -> dict:
    """The wrinkling energy gain at the end of a path: E(wrinkled) − E(axisymmetric).

    The axisymmetric state at ε⁻¹ = ``eps_end`` is solved on the same mesh (Newton from
    the 1D solution at that bendability), so the difference removes the discretisation
    error common to both states, as at the branch switch.
    """
    from fvkfem.analysis.axisymmetric import axisym_problem
    from fvkfem.theory.axisym_fvk import solve_axisym_fvk

    B_end = P.D * scene.Y * scene.length_scale**2
    x_ax = _initial_state(P, scene, ref, rec, axisym=lambda: solve_axisym_fvk(
        axisym_problem(scene, bending_modulus=B_end)))
    res = paths.equilibrium(P, x_ax, log=rec.log)
    e_ax, e_w = float(P.energy(res.x)), float(P.energy(x))
    rec.log(f"energy gain of wrinkling at eps^-1 = {eps_end:.4g}: "
            f"{e_w - e_ax:.6e} ({(e_w - e_ax) / abs(e_ax):+.3e} relative)")
    return {"event": "energy gain", "eps_inv": float(eps_end), "energy_axisymmetric": e_ax,
            "energy_wrinkled": e_w, "axisymmetric_newton_iterations": res.iterations}


def _load_parameter(scene: Scene, param: str) -> tuple[str, float, str]:
    """(problem parameter, SI -> nondimensional factor, SI unit) of a load continuation."""
    L, Y = scene.length_scale, scene.Y
    if param == "pressure":
        return "pressure", L / Y, "Pa"
    return ("T_pre" if scene.outer_bc == "clamped" else "T_edge"), 1.0 / Y, "N/m"


def _solve_load(P, scene, ref, rec, ckpt, center, paths) -> np.ndarray:
    """Continuation in pressure or pre-tension by pseudo-arclength (checkpointed)."""
    cont = scene.continuation
    param = cont["parameter"]
    name, to_nd, unit = _load_parameter(scene, param)
    start, stop = float(cont["start"]), float(cont["stop"])
    L, Y = scene.length_scale, scene.Y
    resume = None
    if ckpt.resumed is not None:
        st, arr = ckpt.resumed["state"], ckpt.resumed["arrays"]
        resume = paths.LoadResume(float(st["sigma"]), float(st["mu"]), float(st["h"]),
                                  float(st["md"]), st["n_negative"], int(st["k"]),
                                  arr["y"], arr["yd"], bool(st["done"]))
        x = ckpt.resumed["x"]
    else:
        P.set_param(name, start * to_nd)
        axisym = None
        if param == "pressure" and start == 0.0 and not scene.has_drops:
            axisym = lambda: None          # no load at the start: the flat sheet is exact
        elif scene.is_axisymmetric and not scene.is_annulus:
            from fvkfem.analysis.axisymmetric import axisym_problem
            from fvkfem.theory.axisym_fvk import solve_axisym_fvk

            field1d = {"pressure": "q"}.get(param) or \
                ("T_pre" if scene.outer_bc == "clamped" else "T_edge")
            axisym = lambda: solve_axisym_fvk(axisym_problem(scene).with_(**{field1d: start}))
        x = _initial_state(P, scene, ref, rec, axisym=axisym)
        res = paths.equilibrium(P, x, log=rec.log)
        x = res.x
    from fvkfem.workflow.analyse import sampler

    def measure(xs):
        if scene.is_annulus:
            return {}
        return {"center_deflection": float(sampler(P, xs)(np.array([[center[0]], [center[1]]]))[0])}

    def to_si(step) -> dict:
        cd = step.extra.get("center_deflection")
        return {"parameter": param, "value": step.lam / to_nd, "unit": unit,
                "energy": step.energy * Y * L**2, "w_max": step.w_max * L,
                "center_deflection": None if cd is None else cd * L,
                "iterations": step.iterations, "method": step.method,
                "dparameter_ds": step.lam_dot, "negative_eigenvalues": step.n_negative,
                "stable": None if step.n_negative is None else step.n_negative == 0,
                "arclength_step": step.arclength, "wall_time_s": step.wall_time_s}

    def event_si(e: dict) -> dict:
        out = {k: v for k, v in e.items() if k not in ("lam", "bracket_lam")}
        out.update(parameter=param, value=e["lam"] / to_nd,
                   bracket=[v / to_nd for v in e["bracket_lam"]], unit=unit)
        return out

    pending: dict[str, Any] = {}

    def on_step(step, xs):
        pending.update(step=to_si(step), x=xs)

    def on_state(state, events):
        ckpt.record(pending["step"], pending["x"],
                    {"kind": "load", "sigma": state.sigma, "mu": state.mu, "h": state.h,
                     "md": state.md, "n_negative": state.n_negative, "k": state.k,
                     "done": state.done},
                    {"y": state.y, "yd": state.yd}, [event_si(e) for e in events])

    x, _, new_events = paths.load_path(
        P, x, name, start * to_nd, stop * to_nd, spacing=cont.get("spacing", "linear"),
        initial_steps=int(cont.get("initial_steps", 10)),
        max_steps=int(cont.get("max_steps", 200)), monitor_stability=scene.needs_stability,
        measure=measure, log=rec.log, on_step=on_step, on_state=on_state, resume=resume)
    steps = list(ckpt.steps)
    events = ckpt.prior_events + _clean([event_si(e) for e in new_events])
    iters = [s["iterations"] for s in steps]
    folds = [e for e in events if e["event"] == "fold"]
    rec.update(newton_iterations=int(np.sum(iters)),
               newton_iterations_per_step=float(np.mean(iters)) if iters else None,
               path=steps, events=events,
               continuation={"parameter": param, "problem_parameter": name, "unit": unit,
                             "start": start, "stop": stop, "steps": len(steps),
                             "folds": len(folds), "method": "pseudo-arclength (Keller), "
                             "landing on stop by Newton; fvkfem.workflow.paths.load_path"})
    return x


def _plot_load_path(rec: RunRecord, case, scene) -> None:
    from fvkfem.io.plots import plot_path

    steps = rec.summary.get("path") or []
    if len(steps) < 2:
        return
    unit = steps[0]["unit"]
    series = {"energy [J]": [s["energy"] for s in steps],
              "max |w| [m]": [s["w_max"] for s in steps],
              "Newton iterations": [s["iterations"] for s in steps]}
    if all(s["negative_eigenvalues"] is not None for s in steps) and scene.needs_stability:
        series["negative eigenvalues"] = [s["negative_eigenvalues"] for s in steps]
    vals = [s["value"] for s in steps]
    try:
        plot_path(rec.out_dir / "continuation.png", vals, series,
                  xlabel=f"{steps[0]['parameter']} [{unit}]",
                  logx=scene.continuation.get("spacing") == "log", mark_changes=None,
                  title=f"{case.name}: continuation in {steps[0]['parameter']}")
    except (RuntimeError, ValueError) as exc:  # a picture must not lose the computed run
        rec.diagnose(f"continuation plot failed: {type(exc).__name__}: {exc}")


# ------------------------------------------------------------------------------ helpers
def _case_at(case, param: str, value: float):
    """A copy of the case with the continuation parameter's case value set to ``value``."""
    if param == "pressure":
        return case.model_copy(update={"loads": case.loads.model_copy(
            update={"pressure": float(value)})})
    outer = case.boundary.outer
    key = "pretension" if hasattr(outer, "pretension") else "tension"
    return case.model_copy(update={"boundary": case.boundary.model_copy(
        update={"outer": outer.model_copy(update={key: float(value)})})})


def _case_at_stop(case):
    """A load continuation is evaluated at its stop value (the case itself otherwise)."""
    c = case.continuation
    if c is None or c.parameter not in ("pressure", "pretension") or c.stop is None:
        return case
    current = case.loads.pressure if c.parameter == "pressure" else case.outer_tension
    return case if c.stop == current else _case_at(case, c.parameter, c.stop)


def _sector_m(sector: float | None) -> int | None:
    """The wavenumber a cyclic sector of ``sector`` degrees was chosen for (360/angle)."""
    if not sector:
        return None
    m = 360.0 / sector
    return int(round(m)) if abs(m - round(m)) < 1e-6 else None


def _clean(events):
    out = []
    for e in events:
        out.append({k: (list(v) if isinstance(v, tuple) else v) for k, v in e.items()
                    if k not in ("vector",)})
    return out


def _mesh_fingerprint(mesh) -> str:
    """SHA-256 (16 hex) of the mesh's vertex coordinates and triangles."""
    h = hashlib.sha256(np.ascontiguousarray(mesh.p, dtype=float).tobytes())
    h.update(np.ascontiguousarray(mesh.t, dtype=np.int64).tobytes())
    return h.hexdigest()[:16]


def _case_hash(case_dict: dict) -> str:
    return hashlib.sha256(json.dumps(case_dict, sort_keys=True).encode()).hexdigest()[:16]


def _diff(a: Any, b: Any, path: str = "") -> list[tuple[str, Any, Any]]:
    """Key paths where two JSON-like values differ: (path, a value, b value)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            p = f"{path}.{k}" if path else str(k)
            if k not in a or k not in b:
                out.append((p, a.get(k, "<absent>"), b.get(k, "<absent>")))
            else:
                out.extend(_diff(a[k], b[k], p))
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        out = []
        for i, (u, v) in enumerate(zip(a, b)):
            out.extend(_diff(u, v, f"{path}[{i}]"))
        return out
    return [] if a == b else [(path or "case", a, b)]


def _read_outputs(out_dir: Path) -> dict[str, str]:
    out = {}
    for name in ("summary.json", "run.log"):
        p = Path(out_dir) / name
        if p.exists():
            out[name] = p.read_text(encoding="utf-8")
    return out


def _restore_outputs(out_dir: Path, backup: dict[str, str]) -> None:
    for name, text in backup.items():
        atomic_write_text(Path(out_dir) / name, text)


class _Checkpoints:
    """The checkpoints of a continuation under DIR/checkpoints/ (atomic writes).

    ``step_XXXX.npz``: ``x`` of the step and the path's extra vectors (``x_prev`` of the
    secant predictor; ``y``, ``yd`` of the arclength state). ``manifest.json`` (rewritten
    after each step, after the step's npz): format, case_hash (of every case key), the
    case, mesh_key, mesh_fingerprint (vertices + triangles), dofs, parameter, n_steps,
    the path's steps and events so far, and ``state``: the scalars to resume from.
    """

    FORMAT = 1

    def __init__(self, out: Path, case):
        self.dir = Path(out) / "checkpoints"
        self.case = json.loads(case.model_dump_json())
        self.key = _case_hash(self.case)
        self.parameter = case.continuation.parameter if case.continuation else None
        self.mesh_key: str | None = None
        self.mesh_fingerprint: str | None = None
        self.dofs: int | None = None
        self.steps: list[dict] = []
        self.prior_events: list[dict] = []
        self.events: list[dict] = []
        self.n = 0
        self.skip = 0
        self.resumed: dict[str, Any] | None = None

    def clear(self) -> None:
        """Remove the checkpoints of an earlier run in this folder."""
        if not self.dir.is_dir():
            return
        for p in list(self.dir.glob("step_*.npz")) + [self.dir / "manifest.json"]:
            if p.exists():
                os.unlink(p)

    def _refuse(self, what: str, path: str, value: Any, allowed: Any) -> None:
        raise _CheckpointMismatch(
            f"cannot resume from {self.dir}: {what}; run without --resume to start "
            "afresh (the checkpoints are then replaced), or use another --out",
            path=path, value=value, allowed=f"{allowed!r} (the checkpointed value)")

    def load(self) -> dict[str, Any] | None:
        """Read the last checkpoint (None if there is none); refuse another case's."""
        mf = self.dir / "manifest.json"
        if not mf.exists():
            return None
        try:
            m = json.loads(mf.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise _CheckpointMismatch(f"cannot resume: {mf} is unreadable ({exc})",
                                      path="--resume", value=str(mf),
                                      allowed="a manifest written by fvkfem run") from None
        if m.get("format") != self.FORMAT:
            self._refuse(f"checkpoint format {m.get('format')!r}, this version writes "
                         f"{self.FORMAT}", "checkpoints.format", self.FORMAT, m.get("format"))
        if m.get("case_hash") != self.key:
            diffs = _diff(m.get("case"), self.case)
            if not diffs:
                diffs = [("case_hash", m.get("case_hash"), self.key)]
            listing = "; ".join(f"{p}: checkpoint {a!r}, case {b!r}" for p, a, b in diffs[:8])
            more = f" (and {len(diffs) - 8} more)" if len(diffs) > 8 else ""
            p0, a0, b0 = diffs[0]
            self._refuse(f"the case differs from the checkpointed one: {listing}{more}",
                         p0, b0, a0)
        n = int(m.get("n_steps", 0))
        if n < 1:
            return None
        with np.load(self.dir / f"step_{n - 1:04d}.npz") as z:
            arrays = {k: np.array(z[k]) for k in z.files}
        self.steps = list(m["steps"])
        self.prior_events = list(m["events"])
        self.events = list(self.prior_events)
        self.n = n
        self.mesh_key, self.mesh_fingerprint = m.get("mesh_key"), m.get("mesh_fingerprint")
        self.dofs = m.get("dofs")
        x = arrays.pop("x")
        self.resumed = {"index": n - 1, "x": x, "arrays": arrays, "state": m["state"]}
        return self.resumed

    def bind(self, mesh_key: str, fingerprint: str, dofs: int) -> None:
        """The mesh of this run; on resume it must be the checkpointed one."""
        if self.resumed is not None:
            for what, mine, theirs in (("mesh_key", mesh_key, self.mesh_key),
                                       ("mesh_fingerprint", fingerprint, self.mesh_fingerprint),
                                       ("dofs", dofs, self.dofs)):
                if mine != theirs:
                    self._refuse(f"the mesh differs from the checkpointed one ({what} "
                                 f"{mine!r} here, {theirs!r} in the checkpoint; the mesh "
                                 "follows discretization.* and --refinement)",
                                 f"mesh.{what}", mine, theirs)
        self.mesh_key, self.mesh_fingerprint, self.dofs = mesh_key, fingerprint, dofs

    def record(self, step: dict, x: np.ndarray, state: dict, arrays: dict,
               events: list[dict]) -> None:
        """Checkpoint one converged step; ``events``: the path's events since the start
        (or since the resume)."""
        if self.skip:
            self.skip -= 1
            return
        self.steps.append(step)
        self.events = self.prior_events + _clean(events)
        self.save(x, state, {k: v for k, v in arrays.items() if v is not None})

    def save(self, x: np.ndarray, state: dict, arrays: dict) -> None:
        self.dir.mkdir(parents=True, exist_ok=True)
        save_npz(self.dir / f"step_{self.n:04d}.npz", x=x, **arrays)
        write_json(self.dir / "manifest.json", {
            "format": self.FORMAT, "case_hash": self.key, "mesh_key": self.mesh_key,
            "mesh_fingerprint": self.mesh_fingerprint, "dofs": self.dofs,
            "parameter": self.parameter, "n_steps": self.n + 1, "case": self.case,
            "steps": self.steps, "events": self.events, "state": state})
        self.n += 1
