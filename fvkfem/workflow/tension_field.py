"""The tension-field model (``model.tension_field: true``): the relaxed membrane of a scene.

The ε → 0 limit the FvK runs are checked against where no axisymmetric theory exists:
:func:`solve_tension_field_2d` builds the relaxed membrane
(:class:`fvkfem.fem.relaxed.RelaxedMembraneProblem`: Pipkin/Steigmann energy, ζ kept, no
bending, barrier regularisation) on a mesh of its own (:func:`tension_field_spec`: no
bending layer and no wrinkles to resolve) with the scene's loads and BCs, follows the
barrier down to ``eta`` (:func:`solve_relaxed`) and measures the state
(:mod:`fvkfem.analysis.tension_field_2d`: regions, tension rays, per drop T_I, T_O, φ and
the wrinkled zone). :func:`run_tension_field` is the pipeline's phase.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fvkfem.analysis.tension_field_2d import (TensionField2D, key_values, measure_all,
                                              ray_alignment, region_areas)
from fvkfem.case.scene import Scene
from fvkfem.errors import ConvergenceError, FvkError, InputError
from fvkfem.fem.relaxed import DEFAULT_ETA, RelaxedMembraneProblem
from fvkfem.geometry import MeshBundle, MeshSpec, Ring, build_mesh, geometry_from_scene
from fvkfem.io.results import RunRecord
from fvkfem.numerics.context import SolverContext, context_or_default
from fvkfem.numerics.newton import newton
from fvkfem.theory.closed_forms import lame_tension_field
from fvkfem.theory.leading_order import universal_constants
from fvkfem.theory.tension_field import solve_tension_field

from .drop_pictures import tension_field_picture
from .problem import scene_loads


def relaxed_problem(scene: Scene, mesh: Any, ctx: SolverContext | None = None, *,
                    eta: float | None = None, stress_scale: float | None = None
                    ) -> RelaxedMembraneProblem:
    """The RelaxedMembraneProblem of a scene (problem units: lengths / L, forces / Y), on a
    MeshBundle (named contact lines) or a bare mesh, with the scene's loads and BCs
    (:func:`fvkfem.workflow.problem.scene_loads`)."""
    bundle = mesh if isinstance(mesh, MeshBundle) else None
    loads, bc = scene_loads(scene, bundle)
    return RelaxedMembraneProblem(bundle.mesh if bundle else mesh, Y=1.0, nu=scene.nu,
                                  loads=loads, bc=bc,
                                  eta=DEFAULT_ETA if eta is None else eta,
                                  stress_scale=stress_scale, ctx=ctx)


def expected_extents(scene: Scene) -> list[tuple[float, float] | None]:
    """Leading-order (L_I, L_O) per drop in units of L from the single-drop TFT at that
    drop's tau_bar (None when unwrinkled); for an annulus [(R_in, L)] from the Lamé TFT.
    Only used to place mesh refinement."""
    out: list[tuple[float, float] | None] = []
    if scene.is_annulus and not scene.has_drops:
        try:
            tf = lame_tension_field(scene.inner_tension, scene.outer_tension,
                                    scene.inner_radius, scene.outer_radius)
        except FvkError:      # the zone would reach the edge: refine the whole sheet
            return [(scene.inner_radius_nd, scene.outer_radius_nd)]
        return [(scene.inner_radius_nd, tf.L / scene.length_scale) if tf.wrinkled else None]
    tau_c = universal_constants().tau_c
    for d, dn in zip(scene.drops, scene.drops_nd):
        tau = d.tau_bar_inf
        if 0 < tau < tau_c:
            s = solve_tension_field(tau)
            out.append((s.L_I * dn.radius, min(s.L_O, 1e3) * dn.radius))
        else:
            out.append(None)
    return out


def tension_field_spec(scene: Scene, refinement: float = 1.0) -> MeshSpec:
    """Mesh sizes for the relaxed membrane (no bending layer, no wrinkles to resolve):

    h_contact = 0.03 R in a band of 0.1 R about each contact line, h_wet = 0.07 R,
    a ring over the predicted wrinkled zone at 0.055 R at its inner edge growing with r,
    h_far = R_out / 21, all divided by ``refinement``. Annulus: h_inner = 0.03 R_in and
    a ring at 0.04 R_in over the predicted zone.
    """
    R_out = scene.outer_radius_nd
    rings = []
    radii = [d.radius for d in scene.drops_nd] or [1.0]
    R0 = min(radii)
    for d, ext in zip(scene.drops_nd, expected_extents(scene) if scene.has_drops else []):
        if ext is None:
            continue
        lo = max(0.5 * ext[0], 0.05)
        hi = min(1.2 * ext[1] + 0.1, 2.0 * R_out)
        rings.append(Ring(lo, hi, 0.055 * d.radius, center=tuple(d.center),
                          scale_with_radius=True))
    kw: dict[str, Any] = {}
    if scene.is_annulus:
        ext = expected_extents(scene)[0] if not scene.has_drops else None
        kw.update(h_inner=0.03 * scene.inner_radius_nd, inner_band=0.1 * scene.inner_radius_nd)
        if ext is not None:
            rings.append(Ring(scene.inner_radius_nd, min(1.2 * ext[1], R_out),
                              0.04 * scene.inner_radius_nd, scale_with_radius=True))
    return MeshSpec(h_far=R_out / 21.0, h_contact=0.03 * R0 if scene.has_drops else None,
                    contact_band=0.1 * R0 if scene.has_drops else 0.0,
                    h_wet=0.07 * R0 if scene.has_drops else None, rings=tuple(rings),
                    grading=0.25, refinement=refinement,
                    notes=("relaxed membrane (tension field) mesh",), **kw)


@dataclass
class RelaxedSolve:
    """Outcome of :func:`solve_relaxed`: the state at the last eta and the path."""

    x: np.ndarray
    eta: float
    stages: list[dict] = field(default_factory=list)   # eta, newton iterations, residual, time
    states: dict[float, np.ndarray] = field(default_factory=dict)   # kept stages (keep=)
    newton_iterations: int = 0
    wall_time_s: float = 0.0


def eta_path(target: float, start: float = 1.0, factor: float = 10.0) -> list[float]:
    """Geometric path start, start/factor, ..., target (target included, > 0)."""
    if not target > 0:
        raise InputError(f"target eta {target}", path="eta", value=target, allowed="> 0")
    e0 = max(start, target)
    n = int(math.floor(math.log(e0 / target) / math.log(factor) + 1e-9))
    path = [e0 / factor ** k for k in range(n + 1)]
    if path[-1] > target * (1.0 + 1e-9):
        path.append(target)
    else:
        path[-1] = target
    return path


def solve_relaxed(problem: RelaxedMembraneProblem, x0: np.ndarray | None = None, *,
                  eta: float = DEFAULT_ETA, start: float = 1.0, factor: float = 10.0,
                  keep: tuple[float, ...] = (), ctx: SolverContext | None = None,
                  callback=None, **newton_kw) -> RelaxedSolve:
    """Path following in the barrier strength: Newton at eta = start, start/factor, ..., eta.

    Each stage starts from the previous converged state (the first from ``x0`` or the flat
    initial state). At large eta the barrier stress sqrt(eta) S acts as an isotropic
    pre-stress and the problem is nearly linear; every stage is a strictly convex smooth
    problem, so Newton with the energy line search converges. ``keep``: etas whose states
    are returned (for the eta -> 0 study). Raises ConvergenceError if a stage fails.
    """
    t0 = time.perf_counter()
    ctx = context_or_default(ctx)
    solver = ctx.linear_solver()
    x = problem.initial_state() if x0 is None else np.array(x0, dtype=float, copy=True)
    out = RelaxedSolve(x=x, eta=eta)
    keep_set = {float(k) for k in keep}
    newton_kw.setdefault("rtol", 1e-10)
    newton_kw.setdefault("max_iter", 60)
    for e in eta_path(eta, start, factor):
        problem.set_param("eta", e)
        ts = time.perf_counter()
        res = newton(problem, x, ctx, linear_solver=solver, **newton_kw)
        x = res.x
        rec = {"eta": e, "iterations": res.iterations, "residual": res.residual_norm,
               "time_s": time.perf_counter() - ts}
        out.stages.append(rec)
        out.newton_iterations += res.iterations
        for k in keep_set:
            if abs(e - k) <= 1e-9 * k:
                out.states[k] = x.copy()
        if callback:
            callback(rec)
    out.x = x
    out.wall_time_s = time.perf_counter() - t0
    return out


def solve_tension_field_2d(scene: Scene, bundle: Any = None, *, refinement: float = 1.0,
                           eta: float | None = None, ctx: SolverContext | None = None,
                           sensitivity: bool = True, keep_fields: bool = True) -> TensionField2D:
    """Solve the relaxed membrane of ``scene`` (``fvkfem.case.scene.Scene``) and measure it.

    ``bundle``: a MeshBundle whose mesh carries every contact line (default: gmsh mesh of
    :func:`tension_field_spec`). ``eta``: the final regularisation (default
    ``fvkfem.fem.relaxed.DEFAULT_ETA``); Newton solves at 10 eta from the flat state, then at
    eta (if that fails, the barrier is followed down from eta = 1e-2 by factors of 10).
    With ``sensitivity`` the quantities at 10 eta are measured too and their change
    reported (an upper estimate of the regularisation error of the run: the quantities
    converge like eta or eta^(1/2)).
    Raises ConvergenceError (a NumericalError) if Newton fails at some stage.
    """
    t0 = time.perf_counter()
    eta = DEFAULT_ETA if eta is None else float(eta)
    diags: list[str] = []
    ctx = context_or_default(ctx)
    if bundle is None:
        bundle = build_mesh(geometry_from_scene(scene), tension_field_spec(scene, refinement),
                            length_scale=scene.length_scale)
    if getattr(bundle, "periodic", None) is not None:
        diags.append("tension field: a cyclic sector mesh was given; the relaxed membrane is "
                     "solved on it without the periodic pairing (full-sheet meshes only)")
    if scene.sector not in (None, "none"):
        diags.append("tension field: discretization.sector is ignored (full sheet)")
    src = getattr(scene.source, "discretization", None)
    if getattr(src, "outer_polygon", "inscribed") != "inscribed":
        diags.append("tension field: discretization.outer_polygon is not applied to the "
                     "tension field's own mesh (its outer polygon is inscribed: an area "
                     "deficit ~ (h/R_out)^2/6 ~ 4e-4 at its h_far = R_out/21)")
    P = relaxed_problem(scene, bundle if isinstance(bundle, MeshBundle) else bundle.mesh, ctx,
                        eta=eta)
    keep = (10.0 * eta, eta) if sensitivity else (eta,)
    try:     # Newton from the flat state straight at 10 eta (convex problem), then eta
        res = solve_relaxed(P, eta=eta, start=10.0 * eta, keep=keep, ctx=ctx)
    except ConvergenceError as exc:
        diags.append(f"tension field: direct solve at eta = {10 * eta:.1e} failed ({exc}); "
                     "followed the barrier down from eta = 1e-2")
        res = solve_relaxed(P, eta=eta, start=max(1e-2, 10.0 * eta), keep=keep, ctx=ctx)
    sens: dict[str, float] = {}
    if sensitivity and len(res.states) == 2:
        P.set_param("eta", 10.0 * eta)
        _, d10, a10 = measure_all(P, res.states[10.0 * eta], scene)
        P.set_param("eta", eta)
        v10 = key_values(d10, a10)
    q, drops, ann = measure_all(P, res.x, scene)
    if sensitivity and len(res.states) == 2:
        v = key_values(drops, ann)
        sens = {k: v10[k] - v[k] for k in v if k in v10}
    ali = ray_alignment(q, [d.center for d in scene.drops_nd]) if scene.has_drops else \
        ray_alignment(q, [(0.0, 0.0)])
    mesh = bundle.mesh
    return TensionField2D(
        converged=True, dofs=int(P.n), newton_iterations=res.newton_iterations,
        wall_time_s=time.perf_counter() - t0, eta=eta, stages=res.stages,
        regions=region_areas(q), ray_alignment=ali, drops=drops, annulus=ann,
        sensitivity=sens, length_scale=scene.length_scale, Y=scene.Y,
        mesh_info={"vertices": int(mesh.p.shape[1]), "elements": int(mesh.t.shape[1]),
                   "h_max": float(mesh.param())},
        diagnostics=diags, problem=P if keep_fields else None,
        x=res.x if keep_fields else None, quadrature=q if keep_fields else None)


def run_tension_field(scene: Scene, rec: RunRecord, ref: Any, ctx: SolverContext, *,
                      refinement: float | None = None) -> TensionField2D:
    """The pipeline's phases of the tension-field model: solve, summary (the contract's
    keys from the first drop; ``drops`` for every drop, with errors against that drop's
    isolated-drop theory; ``tension_field`` the whole measurement), no wrinkle number
    (a tension field has no wavelength)."""
    with rec.phase("solve"):
        tf = solve_tension_field_2d(scene, refinement=refinement if refinement is not None
                                    else scene.discretization.refinement, ctx=ctx)
    with rec.phase("analysis"):
        d = tf.to_dict()
        drops = []
        for k, dm in enumerate(d["drops"]):
            lo = ref.drops[k].theory if k < len(ref.drops) else {}
            zone = dm.get("wrinkled_zone") or {}
            drops.append({**{key: dm[key] for key in ("index", "center", "radius", "T_I",
                                                     "T_O", "phi", "slope_jump")},
                          "wrinkled_zone": zone or None,
                          "errors": {"vs_leading_order": {
                              "T_I": _rel(dm["T_I"], lo.get("T_I")),
                              "T_O": _rel(dm["T_O"], lo.get("T_O")),
                              "phi": _rel(dm["slope_jump"], lo.get("phi")),
                              "L_I": _rel(zone.get("L_I"), lo.get("L_I")),
                              "L_O": _rel(zone.get("L_O"), lo.get("L_O")),
                              "note": "isolated-drop leading-order theory of this drop; "
                                      "differs by O((gamma/Y)^(1/3)) and by the "
                                      "interaction with other drops"}}})
        first = drops[0] if drops else {}
        summary = {"converged": tf.converged, "dofs": tf.dofs,
                   "newton_iterations": tf.newton_iterations,
                   "model": "relaxed membrane (tension field), no bending",
                   "T_I": first.get("T_I"), "T_O": first.get("T_O"),
                   "phi": first.get("phi"),
                   "phi_method": "tension field: slope jump at the contact line "
                                 "(fvkfem.analysis.tension_field_2d)" if drops else None,
                   "wrinkles": None, "drops": drops or None, "tension_field": d,
                   "errors": first.get("errors", {})}
        if scene.is_annulus and d.get("annulus"):
            tf_ref = ref.theory.get("tension_field") or {}
            summary["errors"] = {"vs_tension_field": {"L": _rel(d["annulus"].get("L"),
                                                                tf_ref.get("L"))}}
        rec.update(**summary)
        for msg in tf.diagnostics:
            rec.diagnose(msg)
    if scene.output.pictures:
        with rec.phase("output"):
            try:   # a picture must not lose the computed run
                tension_field_picture(rec.out_dir / "tension_field.png", tf, scene,
                                      title=f"{scene.name}: tension field (relaxed "
                                            "membrane): regions and tension rays")
            except (RuntimeError, ValueError) as exc:
                rec.diagnose(f"tension-field picture failed: {type(exc).__name__}: {exc}")
    return tf


def _rel(a, b):
    if a is None or b is None or b == 0:
        return None
    return float((a - b) / abs(b))
