"""The mesh phase: sector, sizes from the physics, checks before meshing, the mesh bundle.

Sizes (:func:`mesh_spec`) follow the bending boundary layers and the predicted wrinkles
(:func:`fvkfem.geometry.default_spec`; a wrinkle ring about every drop whose theory
predicts wrinkles), with the case's explicit sizes applied last. Before meshing,
:func:`build` refuses a mesh too coarse for the predicted wrinkles (or runs it anyway with
``allow_coarse``, saying so), and :func:`guard` — for every run — a mesh whose predicted
vertices or peak memory do not fit: the estimate (vertices from the size field, DOFs
from the element, memory from the bytes per DOF the benchmarks measured) is compared
with the machine's available memory and ``--max-memory``; the refusal (exit 3) names the
estimate and the refinement that would fit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

from fvkfem.case.scene import Scene
from fvkfem.errors import InputError, ResolutionError
from fvkfem.geometry import (MeshBundle, MeshEstimate, MeshSpec, Ring, available_memory,
                             build_mesh, check_mesh, default_spec, estimate, fit_layers,
                             geometry_from_scene, memory_estimate)
from fvkfem.geometry.budget import MEMORY_BASE

from .reference import WRINKLE_PREFACTOR, Reference
from .tft_mesh import design_spec as tft_design_spec
from .tft_mesh import theory_zones as tft_theory_zones

#: refuse meshes predicted above this many vertices
MAX_VERTICES = 2_000_000
#: share of the available memory a run may plan to use
MEMORY_SHARE = 0.85


def sector_angle(scene: Scene, ref: Reference) -> float | None:
    """Sector angle [deg] of the case: None (full sheet), a number, or 'auto'.

    ``auto``: one wavelength of the critical mode of the axisymmetric state (1D Fourier
    stability at the end of the path), 360/m_c degrees; the sector then admits the
    wavenumbers m_c, 2 m_c, ... only (say so in the summary). Full sheet when the
    axisymmetric state is stable (no critical m). Cyclic sectors exist for the Morley
    element only: ``auto`` that resolves to a sector with another element is refused
    (InputError) before the mesh is made (an angle is refused by the case schema).
    """
    s = scene.sector
    if s in (None, "none"):
        return None
    if s == "auto":
        m = ref.critical_m
        if not m or m < 3:
            return None
        element = scene.discretization.element
        if element != "morley":
            raise InputError(
                f"discretization.sector: auto resolves to a sector of 360/{m} deg here "
                f"(critical m = {m}), but cyclic sectors are implemented for the Morley "
                f"element only (element: {element})", path="discretization.sector",
                value="auto", allowed="none with element argyris or hhj, or element: morley")
        return 360.0 / m
    return float(s)


def sector_m(sector: float | None) -> int | None:
    """The wavenumber a cyclic sector of ``sector`` degrees was chosen for (360/angle)."""
    if not sector:
        return None
    m = 360.0 / sector
    return int(round(m)) if abs(m - round(m)) < 1e-6 else None


def mesh_spec(scene: Scene, ref: Reference, *, refinement: float | None = None,
              eps_inv: float | None = None) -> tuple[MeshSpec, float | None]:
    """Mesh sizes from the physics, case overrides applied; (spec, design N).

    The design wrinkle number N is the largest of the estimate far from threshold,
    7 (R/ℓ_bc)^(1/2) at the largest ε⁻¹ of the run, and the wavenumber the run will show
    first: the sector's own m, else the critical m_c of the axisymmetric state's Fourier
    stability (:func:`design_number` says which).

    ``eps_inv``: the largest bendability the run reaches (default: the physical one); the
    boundary layers and the wrinkles are resolved for it.
    """
    L = scene.length_scale
    disc = scene.discretization
    ref_factor = refinement if refinement is not None else disc.refinement
    ell_bc = (scene.ell_bc / L) if scene.ell_bc else 0.05
    B = scene.B
    if eps_inv is not None and scene.bendability:
        ell_bc *= math.sqrt(scene.bendability / eps_inv)
        B = scene.B * scene.bendability / eps_inv
    # the thinnest contact-line boundary layer l* = (B/T_I)^(1/2) over the drops
    T_I = [d.theory.get("T_I") for d in ref.drops if d.theory.get("T_I")]
    ell_star = math.sqrt(B / min(T_I)) / L if T_I else None
    # each drop's own layer (its theory's T_I; the thinnest one where a drop has none)
    lines = [(scene.drop_center(k), dn.radius,
              math.sqrt(B / ref.drops[k].theory["T_I"]) / L
              if k < len(ref.drops) and ref.drops[k].theory.get("T_I") else
              (ell_star or ell_bc)) for k, dn in enumerate(scene.drops_nd)]
    T_out = scene.outer_tension
    ell_edge = math.sqrt(B / T_out) / L if T_out else None
    T_in = scene.inner_tension if scene.is_annulus else None
    ell_inner = math.sqrt(B / T_in) / L if T_in else None
    N, _ = design_number(scene, ref, ell_bc)
    L_I, L_O = ref.zone(0)   # the base spec about the first drop; the others' rings below
    spec = default_spec(scene.outer_radius_nd, ell_bc, L_I, L_O, N,
                        refinement=ref_factor, ell_star=ell_star, center=scene.drop_center(0),
                        R_in=scene.inner_radius_nd or 0.0,
                        clamped_slope=scene.slope_bc == "clamped",
                        tolerance=disc.tolerance, element=disc.element,
                        contact_lines=lines, ell_edge=ell_edge, ell_inner=ell_inner)
    if spec.rings and len(ref.drops) > 1:      # a wrinkle ring about every other drop too
        h0 = spec.rings[0].h / spec.rings[0].r_in
        extra = tuple(Ring(d.L_I, d.L_O, h0 * d.L_I, center=scene.drop_center(d.index))
                      for d in ref.drops[1:] if d.L_I is not None and d.L_O is not None
                      and d.L_O > d.L_I)
        spec = replace(spec, rings=spec.rings + extra)
    over: dict = {}
    if disc.h_contact is not None:
        over["h_contact"] = disc.h_contact / L
        # an explicit contact-line size replaces the layers there (isotropic, as asked)
        keep = tuple(x for x in spec.layers if not any(
            x.center == c and abs(x.radius - r) <= 1e-12 * max(r, 1.0)
            for c, r, _ in lines))
        if len(keep) != len(spec.layers):
            over["layers"] = keep
            over["contact_band"] = 2.0 * (ell_star or ell_bc)
    if disc.h_far is not None:
        over["h_far"] = disc.h_far / L
    if disc.h_wrinkle is not None and spec.rings:
        over["rings"] = tuple(replace(r, h=disc.h_wrinkle / L) for r in spec.rings)
    if disc.outer_polygon != spec.outer_polygon:
        over["outer_polygon"] = disc.outer_polygon
    return (replace(spec, **over) if over else spec), N


def design_number(scene: Scene, ref: Reference, ell_bc: float) -> tuple[float | None, str]:
    """(N, where it comes from) for the mesh's wrinkle resolution (:func:`mesh_spec`);
    ``ell_bc`` in units of L at the run's largest bendability."""
    est = WRINKLE_PREFACTOR * math.sqrt(1.0 / ell_bc) if ref.N_expected else None
    parts = [f"the estimate far from threshold 7 (R/l_bc)^(1/2) = {est:.3g}"] if est else []
    m_sector = 360.0 / float(scene.sector) if isinstance(scene.sector, (int, float)) else None
    N = est
    if m_sector:
        # an explicit sector admits m_s, 2 m_s, ...; the run follows m_s (the switch picks
        # it): resolve max(design estimate, m_s), not the linear critical m of the full
        # sheet (which grows like eps^-0.57 and would over-resolve far past onset)
        N = max(N or 0.0, m_sector)
        parts.append(f"the sector's m = {m_sector:.3g}")
    elif ref.critical_m:
        N = max(N or 0.0, float(ref.critical_m))
        parts.append(f"the critical m_c = {ref.critical_m} of the axisymmetric state's "
                     "Fourier stability")
    return N, ("N = " + (f"{N:.3g}" if N else "none") + (": the largest of " +
               " and ".join(parts) if parts else ""))


@dataclass
class MeshPlan:
    """What the mesh phase decided: sector, geometry, spec and design wrinkle number
    (``estimate``: the predicted counts, once :func:`guard` has made them)."""

    sector: float | None
    geometry: object
    spec: MeshSpec
    N: float | None
    estimate: MeshEstimate | None = None
    N_source: str = ""
    #: (centre, N, r_lo, r_hi, elements per wavelength) per drop for the resolution check
    #: (a mesh designed from the tension field, :mod:`fvkfem.workflow.tft_mesh`); None:
    #: the reference's zones at N and 10 elements per wavelength
    checks: list | None = None
    design: dict | None = None
    #: what the run must be told about the plan (case keys the plan does not apply)
    diagnostics: tuple[str, ...] = ()


def plan(scene: Scene, ref: Reference, *, refinement: float | None = None,
         eps_inv: float | None = None) -> MeshPlan:
    """Sector, geometry and sizes of the run's mesh (nothing is meshed); a full sheet
    whose reference is the 2D tension field gets the mesh designed from it
    (:func:`fvkfem.workflow.tft_mesh.design_spec`)."""
    sector = sector_angle(scene, ref)
    geom = geometry_from_scene(scene, sector_angle_deg=sector)
    if sector is None:
        zones, N_min = designed_zones(scene, ref)
        if zones is not None:
            return _tft_plan(scene, ref, geom, refinement, eps_inv, zones, N_min)
    spec, N = mesh_spec(scene, ref, refinement=refinement, eps_inv=eps_inv)
    if spec.layers:      # bands clear of every other circle of this geometry
        layers, notes = fit_layers(geom, spec.layers, spec.refinement)
        spec = replace(spec, layers=layers, notes=spec.notes + tuple(notes))
    ell_bc = (scene.ell_bc / scene.length_scale) if scene.ell_bc else 0.05
    if eps_inv is not None and scene.bendability:
        ell_bc *= math.sqrt(scene.bendability / eps_inv)
    return MeshPlan(sector, geom, spec, N, N_source=design_number(scene, ref, ell_bc)[1])


def designed_zones(scene: Scene, ref: Reference) -> tuple[dict | None, float | None]:
    """(zones, N_min) a full-sheet mesh is designed from, or (None, None) for the sizes
    of :func:`mesh_spec`: the 2D tension field where it is the reference; for a centred
    drop whose 1D state is unstable at the run's bendability (``ref.critical_m``: the
    full disc will wrinkle), the axisymmetric theory's zone, with that critical m as a
    lower bound of the design wrinkle number (the quickstart drop: N_CM = 18.7, 1D m_c =
    23, the sector's N = 23)."""
    if ref.tension_field_2d is not None:
        return ref.tension_field_2d, None
    if scene.has_drops and scene.n_drops == 1 and scene.is_axisymmetric and \
            ref.critical_m and ref.drops and ref.drops[0].L_I is not None:
        return tft_theory_zones(scene, ref.drops), float(ref.critical_m)
    return None, None


def _tft_plan(scene: Scene, ref: Reference, geom, refinement: float | None,
              eps_inv: float | None, zones: dict, N_min: float | None) -> MeshPlan:
    """The plan of a mesh designed from the tension field (case sizes applied last)."""
    disc = scene.discretization
    des = tft_design_spec(scene, zones, eps_inv=eps_inv, N_min=N_min,
                          refinement=refinement if refinement is not None else disc.refinement)
    L, spec, over = scene.length_scale, des.spec, {}
    if disc.h_contact is not None:
        over["h_contact"] = disc.h_contact / L
    if disc.h_far is not None:
        over["h_far"] = disc.h_far / L
    if disc.h_wrinkle is not None and spec.zones:
        # the case's size at each zone's inner boundary, growing with r like the
        # wavelength (as mesh_spec's rings); build's resolution check sees the result
        over["zones"] = tuple(replace(z, h=disc.h_wrinkle / L,
                                      r_ref=z.r_in[0] if z.r_in[0] > 0 else z.r_out[0])
                              for z in spec.zones)
    if disc.outer_polygon != spec.outer_polygon:
        over["outer_polygon"] = disc.outer_polygon
    if over:
        spec = replace(spec, **over)
    diagnostics = ()
    if disc.tolerance is not None:
        diagnostics = (f"discretization.tolerance = {disc.tolerance:g} is not applied: this "
                       "full-sheet mesh is designed from the wrinkled zones "
                       f"({des.elements_per_wavelength:g} elements per design wavelength, "
                       "the contact line at the bending length l*), and the tolerance's "
                       "calibrated sizing covers taut scenes only; the error of T_I, T_O, "
                       "phi is not controlled by it (refinement and h_contact, h_wrinkle, "
                       "h_far still apply)",)
    src = ("N = " + ", ".join(f"{d.N_design:.3g}" for d in des.drops) + " per drop: the "
           "design wrinkle number of the tension-field zones (fvkfem.workflow.tft_mesh"
           + (f"; at least the 1D critical m = {N_min:g}" if N_min else "") + ")")
    return MeshPlan(None, geom, spec, des.N if des.drops else None, N_source=src,
                    checks=des.checks(), design=des.to_dict(L), diagnostics=diagnostics)


def guard(scene: Scene, mp: MeshPlan, *, max_memory: float | None = None,
          log: Callable[[str], None] = lambda msg: None) -> dict:
    """Refuse (ResolutionError, exit 3) a run whose mesh or memory would not fit; return
    the estimate (vertices, DOFs, bytes, limit) otherwise."""
    est = mp.estimate = estimate(mp.geometry, mp.spec)
    element = scene.discretization.element
    dofs = est.dofs(w=element)
    need = memory_estimate(dofs, element, stability=scene.needs_stability)
    free = available_memory()
    limit = MEMORY_SHARE * free if max_memory is None else min(float(max_memory),
                                                               MEMORY_SHARE * free)
    out = {"vertices": est.vertices, "dofs": int(dofs), "memory_bytes": need,
           "memory_limit_bytes": limit, "available_bytes": free}
    if mp.design is not None:
        out["mesh_design"] = mp.design
    log(f"estimate: ~{est.vertices:.3g} vertices, ~{dofs:.3g} DOFs, ~{need / 1e9:.3g} GB "
        f"peak (limit {limit / 1e9:.3g} GB)")
    r = mp.spec.refinement
    if est.vertices > MAX_VERTICES:
        fit = r * math.sqrt(MAX_VERTICES / est.vertices) * 0.95
        raise ResolutionError(
            f"mesh too large: about {est.vertices:.3g} vertices predicted at refinement "
            f"{r:g}, above the limit {MAX_VERTICES:.3g}; discretization.refinement <= "
            f"{fit:.3g} (or --refinement) would fit", estimate=est.vertices,
            limit=MAX_VERTICES, refinement_that_fits=fit)
    if need > limit:
        spare = max(limit - MEMORY_BASE, 0.0)
        fit = r * math.sqrt(spare / max(need - MEMORY_BASE, 1.0)) * 0.95
        which = (f"--max-memory {max_memory / 1e9:.3g} GB" if max_memory is not None and
                 max_memory <= MEMORY_SHARE * free else
                 f"{MEMORY_SHARE:.0%} of the {free / 1e9:.3g} GB this machine has free")
        advice = (f"discretization.refinement <= {fit:.3g} (or --refinement {fit:.3g}) "
                  "would fit") if spare > 0 else (
            f"no mesh fits: the process alone takes ~{MEMORY_BASE / 1e9:.2g} GB")
        raise ResolutionError(
            f"run too large for the memory: about {dofs:.3g} DOFs ({est.vertices:.3g} "
            f"vertices) at refinement {r:g} would need ~{need / 1e9:.3g} GB, more than "
            f"{which}; {advice}" + ("; a cyclic sector (discretization.sector) costs about m times "
                           "less" if spare > 0 and scene.is_axisymmetric and scene.sector in
                           ("none", None) else ""),
            estimate_bytes=need, limit_bytes=limit, dofs=dofs,
            refinement_that_fits=fit)
    return out


def build(scene: Scene, ref: Reference, mp: MeshPlan, *, allow_coarse: bool = False,
          diagnose: Callable[[str], None] = lambda msg: None) -> MeshBundle:
    """Check the planned mesh against the predicted wrinkles of every drop and its size,
    then mesh it (gmsh, or the cache)."""
    if mp.checks is not None:
        zones = list(mp.checks)
    else:
        zones = [(scene.drop_center(i), mp.N, *ref.zone(i), 10.0)
                 for i in range(max(1, len(ref.drops)))]
    for center, N, L_I, L_O, per in zones:
        if L_I is None or not N:
            continue
        try:
            check_mesh(mp.spec, mp.geometry, N=N, L_I=L_I, L_O=L_O,
                       center=center, max_vertices=MAX_VERTICES, min_per_wavelength=per,
                       est=mp.estimate)
        except ResolutionError as exc:
            if "too coarse" in str(exc) and not allow_coarse:
                raise ResolutionError(
                    f"{exc} ({mp.N_source}). Or run anyway with --allow-coarse: the wrinkle "
                    "number and amplitude are then set by the mesh, not the physics",
                    **exc.details) from None
            if not allow_coarse or "too coarse" not in str(exc):
                raise
            diagnose(f"resolution: {exc} -- run anyway (--allow-coarse): the wrinkle "
                     "number and amplitude of this run are not trustworthy")
    return build_mesh(mp.geometry, mp.spec, length_scale=scene.length_scale)
