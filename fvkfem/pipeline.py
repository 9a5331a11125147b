"""``fvkfem run``: case -> scene -> reference -> mesh -> problem -> path -> analysis -> record.

:func:`run` validates the case (InputError before any computation), makes the scene (the
one model object the phases take) and the run's solver context, and runs the phases of
:mod:`fvkfem.workflow` in order, each timed and logged; ``summary.json`` is rewritten
after each phase, so a failed or interrupted run keeps what it computed (``converged:
false`` with the reason) and the CLI exits with status 3.

Only what the scene needs is done: no drop, no contact-line terms; ``model.axisymmetric``
-> the 1D full FvK solver; ``model.tension_field`` -> the relaxed membrane (no bending);
no continuation section -> a single solve; stability analysis only when the scene asks
for it. A load path is evaluated at its ``stop`` value:
reference, mesh and summary refer to the end of the path.

Checkpoints (:class:`fvkfem.workflow.checkpoints.Checkpoints`): every converged
continuation step is written to DIR/checkpoints/; ``resume=True`` (``fvkfem run
--resume``) continues an interrupted run from its last checkpoint with the same result as
an uninterrupted one; a checkpoint of another case (any key) or mesh (discretization,
``--refinement``) is refused with an InputError naming what differs, and the interrupted
run's files are left as they were.

``observers``: :class:`fvkfem.numerics.context.Observer` instances that watch the run
(validation and benchmarks observe through them; nothing is patched).
"""

from __future__ import annotations

import json
import signal
from pathlib import Path
from typing import Any, Sequence

from fvkfem.case.loader import load_case, validity_warnings
from fvkfem.case.parameters import PARAMETERS
from fvkfem.case.scene import (MODEL_LIMITS, VALIDITY_THRESHOLDS, Scene,
                               model_limit_violations)
from fvkfem.errors import (FvkError, InputError, Interrupted, ModelValidityError,
                           NumericalError)
from fvkfem.io.results import RunRecord, abandoned_run, save_npz
from fvkfem.numerics.context import Observer, SolverContext
from fvkfem.workflow import mesh, output
from fvkfem.workflow.analyse import analyse_state
from fvkfem.workflow.axisymmetric import run_axisymmetric
from fvkfem.workflow.checkpoints import (CheckpointMismatch, Checkpoints, mesh_fingerprint,
                                         read_outputs, restore_outputs)
from fvkfem.workflow.problem import make_problem
from fvkfem.workflow.progress import Progress
from fvkfem.workflow.reference import reference_predictions
from fvkfem.workflow.solve import solve
from fvkfem.workflow.tension_field import run_tension_field


def run(case_path: Path, out_dir: Path | None = None, *, verbose: bool = True,
        refinement: float | None = None, allow_coarse: bool = False,
        resume: bool = False, observers: Sequence[Observer] = (),
        max_memory: float | None = None) -> dict[str, Any]:
    """Run a case; returns the summary. Raises InputError before any computation.

    ``allow_coarse``: a mesh too coarse for the predicted wrinkles is run anyway, with a
    diagnostic saying the wrinkle number is then set by the mesh (smoke tests, quick looks).
    ``resume``: continue from DIR/checkpoints (see the module docstring); without a
    checkpoint the run starts from the beginning (said in the diagnostics).
    ``max_memory`` [bytes]: refuse (exit 3) a run predicted to need more (default: what
    the machine has free, :func:`fvkfem.workflow.mesh.guard`).
    """
    case = load_case(case_path)
    if case.discretization.sector == "preferred":
        # a scan over sectors (fvkfem.studies.scan), not one mesh: `fvkfem run` dispatches
        raise InputError("discretization.sector: preferred is a scan over sector "
                         "wavenumbers (many runs): run it with `fvkfem run` or `fvkfem "
                         "scan` (fvkfem.studies.scan.run_scan); pipeline.run runs one mesh",
                         path="discretization.sector", value="preferred",
                         allowed="none | auto | an angle (in pipeline.run)")
    out_dir = Path(out_dir) if out_dir is not None else Path("results") / case.name
    case_dict = json.loads(case.model_dump_json())
    ckpt = Checkpoints(out_dir, case_dict,
                       case.continuation.parameter if case.continuation else None)
    backup: dict[str, str] = {}
    if resume:
        ckpt.load()                    # a checkpoint of another case: InputError, no write
        backup = read_outputs(out_dir)
    else:
        ckpt.clear()                   # a fresh run: stale checkpoints must not be resumed
    scene = _scene_at_stop(Scene.from_case(case))
    for path, value, message in model_limit_violations(scene.source):
        if scene.source is not case:          # a load path: its end value is the cause
            c = case.continuation
            path, message = "continuation.stop", (f"continuation.stop = {c.stop:g} "
                                                  f"({c.parameter}), at the end of the path: "
                                                  + message)
        raise ModelValidityError(message + " (refused before any computation)", path=path,
                                 estimate=value)
    _check_backend(scene)
    abandoned = abandoned_run(out_dir)
    rec = RunRecord(out_dir, name=case.name, verbose=verbose,
                    prior_wall_s=_prior_wall(backup) if resume else 0.0)
    if abandoned is not None:
        proc = abandoned.get("process") or {}
        rec.update(previous_run={"status": "interrupted", "process": proc,
                                 "phase": _last_phase(abandoned)})
        rec.diagnose(f"previous run: the run in {out_dir} (process {proc.get('pid')} on "
                     f"{proc.get('host')}) ended without finishing, during its "
                     f"{_last_phase(abandoned)} phase (killed?): reported as interrupted"
                     + ("; resumed from its checkpoints" if resume else ""))
    if backup.get("run.log"):
        with open(rec.out_dir / "run.log", "w", encoding="utf-8") as fh:
            fh.write(backup["run.log"] + "---- resumed ----\n")
    rec.update(case=case_dict, scene=scene.to_dict())
    if resume:
        if ckpt.resumed is None:
            rec.diagnose(f"resume: no checkpoint in {ckpt.dir}; the run starts from the "
                         "beginning")
        else:
            rec.log(f"resume: from checkpoint step {ckpt.resumed['index']} of {ckpt.dir}")
            rec.update(resumed={"from_step": ckpt.resumed["index"],
                                "checkpoint": str(ckpt.dir),
                                "damaged": ckpt.resumed["damaged"]})
        for d in ckpt.damaged:
            rec.diagnose(f"resume: damaged checkpoint: {d}")
    if scene.source is not case:
        c = case.continuation
        rec.diagnose(f"continuation: the path ends at {c.parameter} = {c.stop:g}, not at the "
                     f"case's value; the reference and the summary refer to the end value")
    for w in validity_warnings(scene.source):     # at the end of a load path
        rec.diagnose(f"validity: {w}")
    # quiet runs (--quiet, the runs of a scan or sweep) print nothing, but their run.log
    # still shows the progress of long solves and steps (no bar off a terminal)
    progress = Progress(rec.log, bar=None if verbose else False)
    ctx = SolverContext(scene.discretization.linear_solver,
                        observers=[ckpt, *([progress] if progress else []), *observers],
                        log=rec.log)
    rec.update(linear_solver=ctx.backend)
    try:
        _phases(scene, rec, ctx, ckpt, refinement, allow_coarse, max_memory, progress)
    except CheckpointMismatch:
        restore_outputs(out_dir, backup)   # leave the interrupted run's files as they were
        raise
    except (KeyboardInterrupt, Interrupted) as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        name = signal.Signals(signum).name
        phase, last = rec.current_phase, ckpt.last_step
        rec.update(interrupted={"signal": name, "phase": phase,
                                "last_completed_step": last})
        rec.finish("interrupted", f"interrupted by {name} during the {phase} phase"
                   + (f" after continuation step {last}" if last is not None else "")
                   + "; the summary and checkpoints hold what was computed"
                   + (" (continue with --resume)" if last is not None else ""))
        raise Interrupted(signum, f"run interrupted by {name}" +
                          (f" after step {last}" if last is not None else "")) from None
    except FvkError as exc:
        rec.finish("failed", f"{type(exc).__name__}: {exc}")
        raise
    except Exception as exc:  # a bug: keep the record, then let the traceback through
        rec.finish("failed", f"internal error (please report): {type(exc).__name__}: {exc}")
        raise
    finally:
        if progress is not None:
            progress.close()
    return rec.finish("ok")


def _phases(scene: Scene, rec: RunRecord, ctx: SolverContext, ckpt: Checkpoints,
            refinement: float | None, allow_coarse: bool, max_memory: float | None,
            progress: Progress | None = None) -> None:
    """The phases of a run, in order."""
    with rec.phase("reference"):
        ref = reference_predictions(scene, ctx, refinement=refinement)
        for d in ref.diagnostics:
            rec.diagnose(d)
        rec.update(theory=ref.theory)
        if scene.seeded_start and ref.tension_field_state is None:
            raise NumericalError("model.initial_state: tension_field: the scene's 2D "
                                 "tension field failed (see the diagnostics), so there is "
                                 "no seed; run with initial_state: auto and a bendability "
                                 "path")
    if scene.use_axisymmetric_1d:
        run_axisymmetric(scene, rec, ref)
        return
    if scene.use_tension_field:
        run_tension_field(scene, rec, ref, ctx, refinement=refinement)
        return
    path = PARAMETERS[scene.continuation["parameter"]] if scene.continuation else None
    eps_end = _path_end_bendability(scene)
    with rec.phase("mesh"):
        mp = mesh.plan(scene, ref, refinement=refinement,
                       eps_inv=eps_end if scene.bendability else None)
        for msg in mp.diagnostics:
            rec.diagnose(msg)
        rec.update(estimate=mesh.guard(scene, mp, max_memory=max_memory, log=rec.log))
        with ctx.timed("build_mesh"):
            bundle = mesh.build(scene, ref, mp, allow_coarse=allow_coarse,
                                diagnose=rec.diagnose)
        if bundle.cache_note:
            rec.diagnose(bundle.cache_note)
        rec.update(mesh=bundle.summary(), sector_deg=mp.sector)
        rec.log(f"mesh: {bundle.mesh.p.shape[1]} vertices, {bundle.mesh.t.shape[1]} triangles"
                + (f", sector {mp.sector:g} deg" if mp.sector else ""))
    with rec.phase("setup"):
        P = make_problem(_setup_scene(scene), bundle, ctx,
                         D=scene.D_at(float(scene.continuation["start"]))
                         if path is not None and path.driver == "bendability" else None)
        rec.update(dofs=int(P.n), element=scene.discretization.element)
        if path is not None or scene.seeded_start:
            ckpt.bind(bundle.key, mesh_fingerprint(bundle.mesh), int(P.n))
    if path is not None and progress is not None:
        c = scene.continuation
        progress.path(path.key, float(c["start"]), float(c["stop"]), c["spacing"] == "log",
                      (lambda st: st.eps_inv) if path.driver == "bendability" else
                      (lambda st: st.lam / path.factor(scene)))
    with rec.phase("solve"):
        x, steps = solve(P, scene, ref, ctx, rec, ckpt, mp.sector, eps_end)
    ctx.state("final", P, x)
    with rec.phase("analysis"):
        an = analyse_state(P, x, scene, ref, bundle)
        rec.update(**an.summary)
        save_npz(rec.out_dir / "profiles.npz", **an.profiles)
        for d in an.diagnostics:
            rec.diagnose(d)
        _check_state_validity(an.summary["state_validity"], rec)
    if scene.output.fields or scene.output.pictures:
        with rec.phase("output"):
            output.write_outputs(P, x, scene, ref, rec, steps, an)
            if path is not None and path.driver == "arclength" and scene.output.pictures:
                output.plot_load_path(rec, scene)


def _check_backend(scene: Scene) -> None:
    """A seeded start descends the energy: its linear solver must report the inertia
    (``linear_solver: auto`` can resolve to splu where neither PARDISO nor MUMPS is
    installed); refused before any computation."""
    if not scene.seeded_start:
        return
    name = scene.discretization.linear_solver
    ctx = SolverContext(name)
    if not ctx.has_inertia:
        raise InputError(f"model.initial_state: tension_field descends the energy, which "
                         f"needs a linear solver with inertia; discretization.linear_solver "
                         f"{name!r} resolves to {ctx.backend!r} on this machine (install "
                         "pardiso or mumps, or use initial_state: auto)",
                         path="discretization.linear_solver", value=ctx.backend,
                         allowed="pardiso | mumps")


def _check_state_validity(v: dict, rec: RunRecord) -> None:
    """A computed state beyond :data:`fvkfem.case.scene.MODEL_LIMITS` fails the run (its
    numbers stay in the summary); beyond the warning thresholds it is a diagnostic."""
    slope_lim, strain_lim = MODEL_LIMITS["slope"][0], MODEL_LIMITS["strain"][0]
    warn_slope, warn_strain = VALIDITY_THRESHOLDS["slope"][0], VALIDITY_THRESHOLDS["prestrain"][0]
    s, e = v["max_slope"], v["max_strain"]
    if s > slope_lim or e > strain_lim:
        raise ModelValidityError(
            f"the computed state has slopes up to {s:.3g} and strains up to {e:.3g} "
            f"(limits {slope_lim:g}, {strain_lim:g}): far outside the small-slope, "
            "small-strain FvK model; its numbers are kept in the summary but do not "
            "describe the sheet", max_slope=s, max_strain=e)
    if s > warn_slope:
        rec.diagnose(f"validity: the computed state has slopes up to {s:.3g} > "
                     f"{warn_slope:g}: the small-slope approximation errs by ~{s * s / 3:.0%}")
    if e > warn_strain:
        rec.diagnose(f"validity: the computed state has strains up to {e:.3g} > "
                     f"{warn_strain:g}: strains not small")


def _scene_at_stop(scene: Scene) -> Scene:
    """A load continuation is evaluated at its stop value (the scene itself otherwise)."""
    c = scene.source.continuation if scene.source is not None else None
    if c is None or PARAMETERS[c.parameter].driver != "arclength" or c.stop is None:
        return scene
    return scene if c.stop == PARAMETERS[c.parameter].scene_value(scene) else \
        scene.at(c.parameter, c.stop)


def _setup_scene(scene: Scene) -> Scene:
    """The scene the problem is assembled from: a pressure path that ends at zero
    pressure builds its load with the start value (a zero load vector has no unit)."""
    c = scene.continuation
    if c and c["parameter"] == "pressure" and not scene.pressure:
        return scene.at("pressure", float(c["start"]))
    return scene


def _path_end_bendability(scene: Scene) -> float | None:
    """The largest ε⁻¹ of the run: a bendability path's stop, else the scene's own."""
    c = scene.continuation
    if c and PARAMETERS[c["parameter"]].driver == "bendability":
        return float(c.get("stop") or scene.bendability)
    return scene.bendability


def _last_phase(summary: dict) -> str | None:
    """The phase an abandoned run was in: the first of the phase sequence it had not
    finished (its ``timings_s`` holds the finished ones)."""
    done = set(summary.get("timings_s") or {})
    for ph in ("reference", "mesh", "setup", "solve", "analysis", "output"):
        if ph not in done:
            return ph
    return None


def _prior_wall(backup: dict[str, str]) -> float:
    """Wall time of the run being resumed (its summary), 0 when unknown."""
    try:
        return float(json.loads(backup["summary.json"]).get("wall_time_s") or 0.0)
    except (KeyError, ValueError, TypeError):
        return 0.0
