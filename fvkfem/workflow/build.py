"""Scene -> reference theory, mesh and FvK problem (the glue between the layers).

Units of the 2D problem (those of :class:`fvkfem.fem.problem.FvKProblem`): lengths in
L (the scene's length scale: R of the first drop, R_in of an annulus, R_out of a plate),
forces per length in Y = E t. So Y = 1, D = B/(Y L²), T -> T/Y, p -> p L/Y.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fvkfem.case.schema import Case
from fvkfem.case.scene import Scene
from fvkfem.errors import FvkError, InputError, ModelValidityError

#: design.md / prototype estimate of the wrinkle number far from threshold: N ≈ 7 (R/ℓ_bc)^{1/2}
WRINKLE_PREFACTOR = 7.0


@dataclass
class Reference:
    """Reference predictions for a scene (SI), gathered before any 2D computation."""

    theory: dict[str, Any] = field(default_factory=dict)
    diagnostics: list[str] = field(default_factory=list)
    L_I: float | None = None      # nondimensional (units of L), None if unwrinkled
    L_O: float | None = None
    N_expected: float | None = None
    critical_m: int | None = None  # from the 1D Fourier stability of the axisymmetric state
    axisym: Any = None             # AxisymSolution of the 1D full FvK (when it applies)


def reference_predictions(case: Case, scene: Scene, *, fourier: bool = True) -> Reference:
    """Leading-order theory / TFT, the 1D full FvK state and its per-m stability."""
    ref = Reference()
    L = scene.length_scale
    if scene.has_drops:
        from fvkfem.theory.finite_size import SheetDrop, predict

        d0 = case.drops[0]
        sd = SheetDrop(scene.young_modulus, scene.thickness, scene.nu, d0.surface_tension,
                       d0.contact_angle, R=d0.radius, R_out=scene.outer_radius)
        kw = {"T_pre": scene.outer_tension} if scene.outer_bc == "clamped" else \
            {"T_edge": scene.outer_tension}
        try:
            pred = predict(sd, **kw)
            ref.theory["leading_order"] = pred.to_dict()
            if pred.wrinkled:
                ref.L_I, ref.L_O = pred.L_I / L, pred.L_O / L
        except ModelValidityError as exc:
            ref.diagnostics.append(f"theory: {exc}")
        if scene.n_drops > 1:
            ref.diagnostics.append("theory: the leading-order reference is for an isolated "
                                   "drop (the first); drop-drop interaction is not in it")
        if scene.ell_bc:
            ref.N_expected = WRINKLE_PREFACTOR * math.sqrt(L / scene.ell_bc)
    elif scene.is_annulus:
        from fvkfem.theory.closed_forms import lame_tension_field

        tf = lame_tension_field(scene.inner_tension, scene.outer_tension,
                                scene.inner_radius, scene.outer_radius)
        ref.theory["tension_field"] = tf.to_dict() if hasattr(tf, "to_dict") else vars(tf)
        if tf.wrinkled:
            ref.L_I, ref.L_O = scene.inner_radius / L, tf.L / L
        if scene.bendability:
            ref.N_expected = WRINKLE_PREFACTOR * scene.bendability ** 0.25
    if scene.is_axisymmetric and not scene.is_annulus:
        from fvkfem.analysis.axisymmetric import axisym_problem
        from fvkfem.theory.axisym_fvk import solve_axisym_fvk

        try:
            sol = solve_axisym_fvk(axisym_problem(scene))
            ref.axisym = sol
            ref.theory["axisym_fvk"] = {k: v for k, v in sol.to_dict().items()
                                        if k not in ("problem",)}
        except FvkError as exc:
            ref.diagnostics.append(f"1D axisymmetric FvK reference failed: {exc}")
    if fourier and scene.needs_stability and scene.is_axisymmetric and \
            (ref.axisym is not None or scene.is_annulus) and not scene.has_pressure:
        from fvkfem.analysis.axisymmetric import base_state, scan_modes

        try:
            res = scan_modes(base_state(scene, ref.axisym), scene=scene)
            ref.critical_m = res.critical_m if not res.stable else None
            ref.theory["fourier_stability"] = {"critical_m": res.critical_m,
                                               "stable": res.stable,
                                               "lambda_min_critical": float(res.lambda_min.min())}
        except FvkError as exc:
            ref.diagnostics.append(f"Fourier stability of the axisymmetric state failed: {exc}")
    return ref


def sector_angle(scene: Scene, ref: Reference) -> float | None:
    """Sector angle [deg] of the case: None (full sheet), a number, or 'auto'.

    ``auto``: one wavelength of the critical mode of the axisymmetric state (1D Fourier
    stability at the end of the path), 360/m_c degrees; the sector then admits the
    wavenumbers m_c, 2 m_c, ... only (say so in the summary). Full sheet when the
    axisymmetric state is stable (no critical m).
    """
    s = scene.sector
    if s in (None, "none"):
        return None
    if s == "auto":
        m = ref.critical_m
        if not m or m < 3:
            return None
        return 360.0 / m
    return float(s)


def mesh_spec(case: Case, scene: Scene, ref: Reference, *, refinement: float | None = None,
              eps_inv: float | None = None):
    """Mesh sizes from the physics (fvkfem.geometry.default_spec), case overrides applied.

    ``eps_inv``: the largest bendability the run reaches (default: the physical one); the
    boundary layers and the wrinkles are resolved for it.
    """
    from dataclasses import replace

    from fvkfem.geometry import default_spec

    L = scene.length_scale
    disc = case.discretization
    ref_factor = refinement if refinement is not None else disc.refinement
    ell_bc = (scene.ell_bc / L) if scene.ell_bc else 0.05
    B = scene.B
    if eps_inv is not None and scene.bendability:
        ell_bc *= math.sqrt(scene.bendability / eps_inv)
        B = scene.B * scene.bendability / eps_inv
    ell_star = None
    lo = ref.theory.get("leading_order")
    if lo and lo.get("T_I"):
        ell_star = math.sqrt(B / lo["T_I"]) / L
    N = WRINKLE_PREFACTOR * math.sqrt(1.0 / ell_bc) if ref.N_expected else None
    m_sector = 360.0 / float(scene.sector) if isinstance(scene.sector, (int, float)) else None
    if m_sector:
        # an explicit sector admits m_s, 2 m_s, ...; the run follows m_s (the switch picks
        # it): resolve max(design estimate, m_s), not the linear critical m of the full
        # sheet (which grows like eps^-0.57 and would over-resolve far past onset)
        N = max(N or 0.0, m_sector)
    elif ref.critical_m:
        N = max(N or 0.0, float(ref.critical_m))
    center = tuple(scene.drops_nd[0].center) if scene.drops_nd else (0.0, 0.0)
    spec = default_spec(scene.outer_radius_nd, ell_bc, ref.L_I, ref.L_O, N,
                        refinement=ref_factor, ell_star=ell_star, center=center,
                        R_in=scene.inner_radius_nd or 0.0,
                        clamped_slope=scene.slope_bc == "clamped")
    over = {}
    if disc.h_contact is not None:
        over["h_contact"] = disc.h_contact / L
    if disc.h_far is not None:
        over["h_far"] = disc.h_far / L
    if disc.h_wrinkle is not None and spec.rings:
        over["rings"] = tuple(replace(r, h=disc.h_wrinkle / L) for r in spec.rings)
    return replace(spec, **over) if over else spec, N


def make_problem(case: Case, scene: Scene, mesh, *, D: float | None = None, periodic=None):
    """The FvKProblem of a scene on ``mesh`` (nondimensional; see the module docstring).

    ``periodic``: the cyclic pairing of a sector mesh (``MeshBundle.periodic``).
    """
    from fvkfem.fem import BoundaryConditions, DropLoad, FvKProblem, UniformPressure

    Y, L = scene.Y, scene.length_scale
    loads = []
    for k, d in enumerate(case.drops):
        loads.append(DropLoad(d.radius / L, center=(d.center[0] / L, d.center[1] / L),
                              gamma=d.surface_tension / Y, theta=math.radians(d.contact_angle),
                              param="gamma" if k == 0 else f"gamma_{k + 1}"))
    if scene.pressure:
        loads.append(UniformPressure(scene.pressure * L / Y))
    T = scene.outer_tension / Y
    bc = BoundaryConditions(outer=scene.outer_bc, pretension=T if scene.outer_bc == "clamped" else 0.0,
                            tension=T if scene.outer_bc == "load" else 0.0,
                            slope=scene.slope_bc,
                            inner="load" if scene.is_annulus else None,
                            inner_tension=(scene.inner_tension or 0.0) / Y)
    D = scene.B / (Y * L**2) if D is None else D
    element = case.discretization.element
    return FvKProblem(mesh, Y=1.0, nu=scene.nu, D=D, loads=loads, bc=bc, element=element,
                      periodic=periodic)


def bending_nd(scene: Scene, eps_inv: float) -> float:
    """Nondimensional D at bendability ε⁻¹ (drops: γR²/B; annulus: T_in R_in²/B)."""
    if not scene.bendability_tension:
        raise InputError("continuation in bendability needs a drop or an annulus",
                         path="continuation.parameter", value="bendability",
                         allowed="pretension | pressure for this scene")
    B = scene.bendability_tension * scene.length_scale**2 / eps_inv
    return B / (scene.Y * scene.length_scale**2)


def vertex_values(problem, x: np.ndarray) -> dict[str, np.ndarray]:
    """u (2, nv) and w (nv) at the mesh vertices (w: the conforming companion E w)."""
    u, _ = problem.split(x)
    nd = problem.basis_u.nodal_dofs  # (2, nv): u_x, u_y vertex DOFs of vector P2
    uv = np.vstack([u[nd[0]], u[nd[1]]])
    Ew = problem.w_conforming(x)
    wv = Ew[problem.spaces.basis_c.nodal_dofs[0]]
    return {"u": uv, "w": wv}


def initial_from_axisym(problem, sol, scene: Scene) -> np.ndarray:
    """A 2D state from a 1D axisymmetric solution: u = u_r(r) e_r, w = w(r) (L² projections).

    A Newton start that is already in the basin of the axisymmetric branch: at low
    tension a full drop load applied to a flat sheet diverges (design.md, prototype).
    """
    L = scene.length_scale
    c = np.asarray(scene.drops_nd[0].center if scene.drops_nd else (0.0, 0.0), float)
    R = sol.problem.drop.R if sol.problem.drop is not None else None

    def radial(key, x):
        rr = np.hypot(x[0] - c[0], x[1] - c[1]) * L
        shape = rr.shape
        rr = rr.ravel()
        out = np.empty_like(rr)
        if R is None:
            out[:] = sol.fields(rr)[key]
        else:
            wet = rr <= R
            if wet.any():
                out[wet] = sol.fields(rr[wet], side=-1)[key]
            if (~wet).any():
                out[~wet] = sol.fields(rr[~wet], side=+1)[key]
        return out.reshape(shape), (rr.reshape(shape))

    def fu(x):
        ur, rr = radial("u", x)
        d0, d1 = x[0] - c[0], x[1] - c[1]
        rn = np.maximum(np.hypot(d0, d1), 1e-300)
        return np.array([ur / L * d0 / rn, ur / L * d1 / rn])

    def fw(x):
        return radial("w", x)[0] / L

    y = np.zeros(problem.Ntot)
    y[: problem.Nu] = problem.basis_u.project(fu)
    y[problem.Nu:problem.Nu + problem.Nw] = problem.basis_w.project(fw)
    return problem.restrict(problem.apply_bc(y))
