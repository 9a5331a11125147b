"""``fvkfem run``: case -> scene -> reference -> mesh -> solve path -> analyse -> write.

Only what the scene needs is done: no drop, no contact-line terms; ``model.axisymmetric``
-> the 1D full FvK solver; no continuation section -> a single solve; stability analysis
only when the scene asks for it. Every phase is timed and logged; ``summary.json`` is
rewritten after each phase, so a failed or interrupted run keeps what it computed
(``converged: false`` with the reason) and the CLI exits with status 3.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from fvkfem.case.loader import load_case, validity_warnings
from fvkfem.case.scene import Scene
from fvkfem.errors import FvkError, NumericalError
from fvkfem.io.results import RunRecord, save_npz, write_json
from fvkfem.workflow import build


def run(case_path: Path, out_dir: Path | None = None, *, verbose: bool = True,
        refinement: float | None = None, allow_coarse: bool = False) -> dict[str, Any]:
    """Run a case; returns the summary. Raises InputError before any computation.

    ``allow_coarse``: a mesh too coarse for the predicted wrinkles is run anyway, with a
    diagnostic saying the wrinkle number is then set by the mesh (smoke tests, quick looks).
    """
    case = load_case(case_path)
    scene = Scene.from_case(case)
    out_dir = Path(out_dir) if out_dir is not None else Path("results") / case.name
    rec = RunRecord(out_dir, name=case.name, verbose=verbose)
    rec.update(case=json.loads(case.model_dump_json()), scene=scene.to_dict())
    for w in validity_warnings(case):
        rec.diagnose(f"validity: {w}")
    try:
        _run(case, scene, rec, refinement, allow_coarse)
    except KeyboardInterrupt:
        rec.finish("interrupted", "interrupted by the user (KeyboardInterrupt); the summary "
                                  "and checkpoints hold what was computed")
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
         allow_coarse: bool = False) -> None:
    with rec.phase("reference"):
        ref = build.reference_predictions(case, scene)
        for d in ref.diagnostics:
            rec.diagnose(d)
        rec.update(theory=ref.theory)
    if scene.use_axisymmetric_1d:
        _run_1d(case, scene, rec, ref)
        return
    _run_2d(case, scene, rec, ref, refinement, allow_coarse)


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


def _run_2d(case, scene, rec: RunRecord, ref, refinement, allow_coarse: bool = False) -> None:
    from fvkfem.geometry import build_mesh, check_mesh, geometry_from_scene
    from fvkfem.workflow import paths

    cont = scene.continuation
    eps_target = scene.bendability
    eps_end = eps_target
    if cont and cont.get("parameter") == "bendability":
        eps_end = float(cont.get("stop") or eps_target)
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
        if cont and cont.get("parameter") == "bendability":
            D0 = build.bending_nd(scene, float(cont["start"]))
        P = build.make_problem(case, scene, bundle.mesh, D=D0,
                               periodic=getattr(bundle, "periodic", None))
        rec.update(dofs=int(P.n), element=case.discretization.element)
    ckpt = _Checkpoints(rec.out_dir, case, bundle.key)
    steps, events = [], []
    with rec.phase("solve"):
        x = P.initial_state()
        if scene.is_axisymmetric and not scene.is_annulus:
            # start from the 1D axisymmetric solution at the first parameter value
            from fvkfem.analysis.axisymmetric import axisym_problem
            from fvkfem.theory.axisym_fvk import solve_axisym_fvk

            B0 = None if D0 is None else D0 * scene.Y * scene.length_scale**2
            try:
                sol0 = ref.axisym if B0 is None else solve_axisym_fvk(
                    axisym_problem(scene, bending_modulus=B0))
                if sol0 is not None:
                    x = build.initial_from_axisym(P, sol0, scene)
                    rec.log("initial state: the 1D axisymmetric solution, projected")
            except FvkError as exc:
                rec.diagnose(f"no 1D initial state ({exc}); starting from the flat sheet")
        res = paths.equilibrium(P, x, log=rec.log)
        x, iters = res.x, res.iterations
        rec.update(newton_iterations=iters)
        if cont and cont.get("parameter") == "bendability":
            r_lo = max(0.5 * (ref.L_I or 0.8), 1.02 * (scene.inner_radius_nd or 0.0))
            r_hi = min(1.2 * (ref.L_O or 2.0), 0.95 * scene.outer_radius_nd)
            x, steps, events = paths.bendability_path(
                P, x, float(cont["start"]), eps_end, lambda e: build.bending_nd(scene, e),
                center=center, radii=(r_lo, r_hi), monitor_stability=scene.needs_stability,
                log=rec.log, on_step=ckpt.save)
            iters = [s.iterations for s in steps]
            rec.update(newton_iterations=int(np.sum(iters)),
                       newton_iterations_per_step=float(np.mean(iters)),
                       path=[s.to_dict() for s in steps], events=_clean(events))
        elif scene.needs_stability and ref.L_I is not None:
            r_lo = max(0.8 * ref.L_I, 1.02 * (scene.inner_radius_nd or 0.0))
            r_hi = min(ref.L_O, 0.95 * scene.outer_radius_nd)
            st = paths.stability(P, x, center=center, radii=np.linspace(r_lo, max(r_hi, 1.01 * r_lo), 5))
            rec.update(stability=st.to_dict())
            if not st.stable:
                amp = 0.02 * float(np.max(np.abs(P.split(x)[1])))
                x, r2, info = paths.branch_switch(P, x, st.modes[0], amplitude=amp, log=rec.log)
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


def _clean(events):
    out = []
    for e in events:
        out.append({k: (list(v) if isinstance(v, tuple) else v) for k, v in e.items()
                    if k not in ("vector",)})
    return out


class _Checkpoints:
    """One .npz per converged continuation step under DIR/checkpoints/ (atomic writes)."""

    def __init__(self, out: Path, case, mesh_key: str):
        self.dir = Path(out) / "checkpoints"
        self.key = hashlib.sha256((case.model_dump_json() + mesh_key).encode()).hexdigest()[:16]
        self.mesh_key = mesh_key
        self.n = 0

    def save(self, step, x) -> None:
        if self.n == 0:
            self.dir.mkdir(exist_ok=True)
            write_json(self.dir / "manifest.json", {"case_hash": self.key,
                                                    "mesh_key": self.mesh_key})
        save_npz(self.dir / f"step_{self.n:04d}.npz", x=x, eps_inv=step.eps_inv, D=step.D,
                 energy=step.energy, branch=step.branch,
                 m=-1 if step.wrinkle_number is None else step.wrinkle_number)
        self.n += 1
