"""What a 2D tension-field (relaxed membrane) state predicts: the measurements.

:func:`measure_all` measures a converged state of
:class:`fvkfem.fem.relaxed.RelaxedMembraneProblem` (solved by
:func:`fvkfem.workflow.tension_field.solve_tension_field_2d`, the ``model.tension_field``
model); :class:`TensionField2D` holds the result, ``to_dict()`` in SI units. Per drop
(each about its own centre):

* ``T_I``, ``T_O``: the contact-line average of sigma_rr = e_r . N e_r on the wet / dry
  side, from in-plane equilibrium as a domain integral over a band on each side
  (:func:`contact_line_fluxes`; on polar meshes h = 0.14 / 0.1 / 0.07 R: 2.7e-3 / 1.2e-3 /
  6.7e-4 relative error, where the one-sided trace of the P2 stress on the contact-line
  edges, also reported, has 7e-2 / 4.7e-2 / 1.7e-2 on the wet side);
* ``phi``: the paper's angle, the slope jump at the contact line,
  phi = atan<d_r zeta>_wet - atan<d_r zeta>_dry (no bending layer in this model, so the
  traces are the intermediate-scale slopes), and ``slope_jump`` = <d_r zeta>_wet -
  <d_r zeta>_dry, the small-slope quantity the leading-order theory's phi is (they differ
  by -phi^3/3: 1e-3 relative at phi = 0.056);
* the wrinkled zone: the indicator chi = e2 + nu e1 of the strain (chi < 0 with e1 > 0:
  wrinkled, the unregularised law's criterion) L2-projected on P2 and sampled along rays
  from the drop centre; per direction the wrinkled interval containing the contact line
  gives (L_I, L_O) (linear interpolation of the sign change), and L_I, L_O are their
  averages over the directions;
* regions: taut / wrinkled / slack labels at the quadrature points and their areas;
  principal stresses and the tension-ray direction n1 (of the larger principal stress).

Units inside: lengths in L (the scene's length scale), forces per length in Y = E t.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fvkfem.analysis.profiles import polar_stress
from fvkfem.analysis.sampling import P2Sampler
from fvkfem.fem import circle_facets
from fvkfem.fem.relaxed_law import REGION_NAMES, SLACK, TAUT, WRINKLED, evaluate

#: directions of the per-direction extent (rays from each drop centre)
N_DIRECTIONS = 72


# ----------------------------------------------------------------------------- measuring
def principal_frames(N: np.ndarray):
    """Principal stresses (s1 >= s2) and the tension-ray angle psi (n1 = (cos, sin) psi)."""
    a, b, c = N[0, 0], N[1, 1], 0.5 * (N[0, 1] + N[1, 0])
    m, d = 0.5 * (a + b), 0.5 * (a - b)
    rho = np.hypot(d, c)
    return m + rho, m - rho, 0.5 * np.arctan2(c, d)


def region_areas(q: dict) -> dict[str, float]:
    """Area of the taut / wrinkled / slack quadrature-point labels (units of L^2)."""
    reg, dx = np.asarray(q["region"]), np.asarray(q["dx"])
    return {REGION_NAMES[k]: float(np.sum(dx[reg == k])) for k in (TAUT, WRINKLED, SLACK)}


def contact_line_traces(problem, x: np.ndarray, center, R: float) -> dict[str, float]:
    """Wet/dry one-sided traces on the contact line |x - c| = R (contact-line averages):
    sigma_rr, sigma_tt, d_r zeta; the law at the problem's current eta."""
    from skfem import ElementTriP2, ElementVector, InteriorFacetBasis


    mesh = problem.mesh
    c = np.asarray(center, dtype=float)
    facets = circle_facets(mesh, c, R, allow_open=True)
    u, w = problem.split(x)
    cent = mesh.p[:, mesh.t].mean(axis=1)
    out: dict[str, dict[str, float]] = {"wet": {}, "dry": {}}
    vals: dict[str, list] = {}
    for side in (0, 1):
        fu = InteriorFacetBasis(mesh, ElementVector(ElementTriP2()), facets=facets, side=side,
                                intorder=6)
        fw = InteriorFacetBasis(mesh, ElementTriP2(), facets=facets, side=side, intorder=6)
        Gu = np.asarray(fu.interpolate(u).grad)
        g = np.asarray(fw.interpolate(w).grad)
        eps = 0.5 * (Gu + np.swapaxes(Gu, 0, 1)) + 0.5 * g[:, None] * g[None, :]
        N = evaluate(eps, problem.Y, problem.nu, problem.eta_abs, tangent=False).N
        X = np.asarray(fu.global_coordinates())
        d = X - c.reshape(2, 1, 1)
        r = np.hypot(d[0], d[1])
        er = d / r
        srr = np.einsum("i...,ij...,j...->...", er, N, er)
        et = np.array([-er[1], er[0]])
        stt = np.einsum("i...,ij...,j...->...", et, N, et)
        slope = np.einsum("i...,i...->...", er, g)
        elem = mesh.f2t[side, facets]
        wet = np.hypot(*(cent[:, elem] - c.reshape(2, 1))) < R
        vals[side] = (wet, srr, stt, slope, np.asarray(fu.dx))
    w0, w1 = vals[0][0], vals[1][0]
    if np.any(w0 == w1):
        raise ValueError("contact-line facets without a wet and a dry side")
    for name, k in (("sigma_rr", 1), ("sigma_tt", 2), ("slope", 3)):
        wet = np.where(w0[:, None], vals[0][k], vals[1][k])
        dry = np.where(w0[:, None], vals[1][k], vals[0][k])
        dx = vals[0][4]
        out["wet"][name] = float(np.sum(wet * dx) / np.sum(dx))
        out["dry"][name] = float(np.sum(dry * dx) / np.sum(dx))
    return {"T_I": out["wet"]["sigma_rr"], "T_O": out["dry"]["sigma_rr"],
            "hoop_wet": out["wet"]["sigma_tt"], "hoop_dry": out["dry"]["sigma_tt"],
            "slope_wet": out["wet"]["slope"], "slope_dry": out["dry"]["slope"],
            "phi": math.atan(out["wet"]["slope"]) - math.atan(out["dry"]["slope"])}


def polygon_radius(mesh, center, R: float, theta: np.ndarray) -> np.ndarray:
    """Radius of the contact-line chord polygon (the mesh's circle |x - c| = R) at polar
    angles ``theta`` about ``center``: d / cos(theta - theta_mid) on each chord."""

    c = np.asarray(center, float)
    f = circle_facets(mesh, c, R, allow_open=True)
    a = np.arctan2(mesh.p[1, mesh.facets[:, f]] - c[1], mesh.p[0, mesh.facets[:, f]] - c[0])
    lo = a.min(axis=0)
    hi = a.max(axis=0)
    wrap = hi - lo > np.pi                      # the chord across theta = +-pi
    lo, hi = np.where(wrap, hi, lo), np.where(wrap, lo + 2 * np.pi, hi)
    order = np.argsort(lo)
    lo, hi = lo[order], hi[order]
    half = 0.5 * (hi - lo)
    mid = lo + half
    d = R * np.cos(half)
    th = np.mod(np.asarray(theta) - lo[0], 2 * np.pi) + lo[0]
    k = np.clip(np.searchsorted(lo, th, side="right") - 1, 0, lo.size - 1)
    inside = th <= hi[k] + 1e-12
    out = np.where(inside, d[k] / np.cos(th - mid[k]), R)   # outside an open arc: circle
    return out


def contact_line_fluxes(q: dict, center, R: float, band: float, mesh=None) -> dict[str, float]:
    """Contact-line averages of sigma_rr from the wet and dry sides as domain integrals.

    In-plane equilibrium (div N = 0 off the contact line) with the test field
    v = f e_r, f = (1 - s/band)^3 of the radial distance s from the contact line (1 on it,
    0 with zero slope and curvature at the band's end, so elements cut there add no
    O(h/band) quadrature error), gives

        2 pi R <sigma_rr>(R^-) =  int_wet-band  f_r N_rr + (f/r) N_tt dA,
        2 pi R <sigma_rr>(R^+) = -int_dry-band  f_r N_rr + (f/r) N_tt dA.

    The mesh's contact line is the chord polygon: s is measured from the polygon
    (``mesh`` given) so that f = 1 exactly on it; then the boundary term is
    int e_r . N n ds over the chords = 2 pi R sigma_rr(R) exactly for sigma_rr ~ 1/r. An
    integral of the FE stress, hence more accurate than a one-sided trace. The bands must
    not reach another drop or the edge (see :func:`flux_band`).
    """
    X = np.asarray(q["x"])
    c = np.asarray(center, float)
    r, _, _, srr, stt = polar_stress(X, np.asarray(q["N"]), c)
    d0, d1 = X[0] - c[0], X[1] - c[1]
    dx = np.asarray(q["dx"])
    rp = R if mesh is None else polygon_radius(mesh, c, R, np.arctan2(d1, d0))
    scale = R / rp                              # maps the polygon onto the circle radially
    rs = r * scale
    cent = X.mean(axis=-1)
    rc = np.hypot(cent[0] - c[0], cent[1] - c[1])[:, None]
    out = {}
    for side, sgn in (("wet", -1.0), ("dry", 1.0)):
        this = (rc < R) if side == "wet" else (rc > R)
        t = (rs - R) * sgn / band                      # 0 on the polygon, 1 at the band end
        sel = this & (t <= 1)
        tt = np.clip(t, 0.0, 1.0)
        f = (1.0 - tt) ** 3
        fp = np.where(t < 0, 0.0, -3.0 * sgn * (1.0 - tt) ** 2 / band) * scale
        integ = (fp * srr + f / np.maximum(r, 1e-300) * stt) * dx
        out[side] = float(-sgn * np.sum(integ[sel]) / (2 * np.pi * R))
    return {"T_I": out["wet"], "T_O": out["dry"]}


def wrinkle_indicator(problem, q: dict) -> np.ndarray:
    """P2 DOFs of the L2 projection of chi = e2 + nu e1 (slack points: chi = e1 < 0 is
    kept negative, so a slack zone counts as non-taut)."""
    import scipy.sparse.linalg as spla
    from skfem import BilinearForm, LinearForm

    e = np.asarray(q["principal_strain"])
    chi = e[1] + problem.nu * e[0]
    chi = np.where(e[0] <= 0.0, np.minimum(chi, e[0]), chi)
    basis = problem.basis_w

    @BilinearForm
    def mass(u, v, w):
        return u * v

    @LinearForm
    def rhs(v, w):
        return w.chi * v

    M = mass.assemble(basis)
    b = rhs.assemble(basis, chi=chi)
    return spla.spsolve(M.tocsc(), b)


def _boundary_distance(mesh, center, dirs, t_min: float = 0.0) -> np.ndarray:
    """Distance from ``center`` along each direction to the first boundary edge beyond
    ``t_min`` (e.g. past the hole of an annulus)."""
    bf = mesh.boundary_facets()
    A = mesh.p[:, mesh.facets[0, bf]]
    B = mesh.p[:, mesh.facets[1, bf]]
    c = np.asarray(center, float).reshape(2, 1)
    out = np.full(dirs.shape[1], np.inf)
    for k in range(dirs.shape[1]):
        d = dirs[:, k:k + 1]
        e = B - A
        # c + t d = A + s e  ->  [d, -e] [t, s]^T = A - c
        det = d[0] * (-e[1]) - d[1] * (-e[0])
        ok = np.abs(det) > 1e-14
        rhs = A - c
        t = (rhs[0] * (-e[1]) - rhs[1] * (-e[0])) / np.where(ok, det, 1.0)
        s = (d[0] * rhs[1] - d[1] * rhs[0]) / np.where(ok, det, 1.0)
        hit = ok & (t > t_min + 1e-12) & (s >= -1e-12) & (s <= 1 + 1e-12)
        if hit.any():
            out[k] = float(t[hit].min())
    return out


def zone_along_rays(sample, mesh, center, r_anchor: float, r_start: float = 0.0, *,
                    n_dir: int = N_DIRECTIONS, dr: float = 0.005):
    """Per direction, the interval of chi < 0 containing (or starting nearest to) r_anchor.

    Returns (angles, L_I, L_O, reaches_edge) arrays; NaN where the direction has no
    wrinkled point near the anchor. ``sample(values_points)`` evaluates chi at (2, n).
    """
    ang = 2.0 * np.pi * (np.arange(n_dir) + 0.5) / n_dir
    dirs = np.vstack([np.cos(ang), np.sin(ang)])
    dist = _boundary_distance(mesh, center, dirs, t_min=r_start)
    LI = np.full(n_dir, np.nan)
    LO = np.full(n_dir, np.nan)
    edge = np.zeros(n_dir, dtype=bool)
    c = np.asarray(center, float)
    for k in range(n_dir):
        r_max = 0.998 * dist[k]
        r = np.arange(max(r_start, 1e-6), r_max, dr)
        if r.size < 3:
            continue
        pts = c[:, None] + r[None, :] * dirs[:, k:k + 1]
        chi = sample(pts)
        neg = chi < 0.0
        if not neg.any():
            continue
        ia = int(np.argmin(np.abs(r - r_anchor)))
        if not neg[ia]:       # anchor taut: take the nearest wrinkled point
            cand = np.nonzero(neg)[0]
            ia = int(cand[np.argmin(np.abs(r[cand] - r_anchor))])
        i0 = ia
        while i0 > 0 and neg[i0 - 1]:
            i0 -= 1
        i1 = ia
        while i1 < r.size - 1 and neg[i1 + 1]:
            i1 += 1

        def cross(i, j):
            return float(r[i] - chi[i] * (r[j] - r[i]) / (chi[j] - chi[i]))

        LI[k] = cross(i0 - 1, i0) if i0 > 0 else float(r[0])
        if i1 < r.size - 1:
            LO[k] = cross(i1, i1 + 1)
        else:
            LO[k] = float(r_max)
            edge[k] = True
    return ang, LI, LO, edge


@dataclass
class DropMeasure:
    """Per-drop results (nondimensional: lengths / L, tensions / Y)."""

    index: int
    center: tuple[float, float]
    radius: float
    T_I: float
    T_O: float
    phi: float
    slope_wet: float
    slope_dry: float
    hoop_wet: float
    hoop_dry: float
    L_I: float | None
    L_O: float | None
    angles: np.ndarray = field(repr=False)
    L_I_dir: np.ndarray = field(repr=False)
    L_O_dir: np.ndarray = field(repr=False)
    edge_dir: np.ndarray = field(repr=False)
    notes: list[str] = field(default_factory=list)
    T_I_trace: float | None = None    # one-sided traces (second reading of T_I, T_O)
    T_O_trace: float | None = None
    flux_band: float | None = None


def flux_band(mesh, center, R: float, others=()) -> float:
    """Band width of :func:`contact_line_fluxes`: max(0.4 R, 6 x the contact-line edge
    length), at most half the distance to another drop's contact line or the sheet edge
    and R/2 (measured on polar meshes: 0.1 R at h = 0.14 R is too narrow, +1.4e-2; 0.2 R
    gives 1.5e-3). The band is 0.4 R, the same on every mesh with h <= R/15 (for a drop
    >= 0.8 R from the edge and from other drops' contact lines): a band
    that shrinks with h changes the measured quantity with the mesh (with max(0.15 R,
    6 h) the T_I error's local h-rate stepped from 1.37 to 2.00 where the band stopped
    shrinking: validation/benchmarks/tft_convergence_levels.md)."""

    f = circle_facets(mesh, np.asarray(center, float), R, allow_open=True)
    h = float(np.mean(np.linalg.norm(mesh.p[:, mesh.facets[0, f]] - mesh.p[:, mesh.facets[1, f]],
                                     axis=0)))
    band = max(0.4 * R, 6.0 * h)
    c = np.asarray(center, float)
    bv = np.unique(mesh.facets[:, mesh.boundary_facets()])
    gap = [float(np.min(np.hypot(*(mesh.p[:, bv] - c[:, None])))) - R]
    for oc, oR in others:
        gap.append(float(np.hypot(*(np.asarray(oc, float) - c))) - R - oR)
    return float(min(band, 0.5 * min(gap), 0.5 * R))


def measure_drop(problem, x, q, chi_sample, k: int, drop, others=()) -> DropMeasure:
    """T_I, T_O, phi and the wrinkled-zone extent of drop ``k`` (see module docstring).
    ``others``: (center, radius) of the other drops (they limit the flux bands)."""
    tr = contact_line_traces(problem, x, drop.center, drop.radius)
    band = flux_band(problem.mesh, drop.center, drop.radius, others)
    fl = contact_line_fluxes(q, drop.center, drop.radius, band, mesh=problem.mesh)
    ang, LI, LO, edge = zone_along_rays(chi_sample, problem.mesh, drop.center, drop.radius,
                                        dr=0.0025 * drop.radius)
    notes = []
    ok = np.isfinite(LI) & np.isfinite(LO)
    if not ok.any():
        L_I = L_O = None
        notes.append("no wrinkled zone around this drop")
    else:
        if not ok.all():
            notes.append(f"{int((~ok).sum())} of {ok.size} directions have no wrinkled "
                         "interval near the contact line (taut there)")
        if edge[ok].any():
            notes.append(f"the wrinkled zone reaches the sheet edge in {int(edge[ok].sum())} "
                         "directions (L_O there is the edge distance)")
        L_I, L_O = float(np.mean(LI[ok])), float(np.mean(LO[ok]))
    return DropMeasure(k, tuple(float(v) for v in drop.center), float(drop.radius),
                       fl["T_I"], fl["T_O"], tr["phi"], tr["slope_wet"], tr["slope_dry"],
                       tr["hoop_wet"], tr["hoop_dry"], L_I, L_O, ang, LI, LO, edge, notes,
                       T_I_trace=tr["T_I"], T_O_trace=tr["T_O"], flux_band=band)


def ray_alignment(q: dict, centers) -> float | None:
    """Area-weighted mean |sin| of the angle between the tension ray n1 and the radial
    direction from the nearest drop centre, over the wrinkled points (0: radial rays)."""
    reg = np.asarray(q["region"])
    sel = reg == WRINKLED
    if not sel.any():
        return None
    _, _, psi = principal_frames(np.asarray(q["N"]))
    X = np.asarray(q["x"])
    C = np.asarray(centers, float).reshape(-1, 2)
    d2 = np.stack([(X[0] - c[0]) ** 2 + (X[1] - c[1]) ** 2 for c in C])
    near = np.argmin(d2, axis=0)
    dxr = X[0] - C[near, 0]
    dyr = X[1] - C[near, 1]
    theta = np.arctan2(dyr, dxr)
    s = np.abs(np.sin(psi - theta))
    dx = np.asarray(q["dx"])
    return float(np.sum((s * dx)[sel]) / np.sum(dx[sel]))


# ----------------------------------------------------------------------------- result
@dataclass
class TensionField2D:
    """The 2D tension-field solution of a scene and its measurements (see ``to_dict``)."""

    converged: bool
    dofs: int
    newton_iterations: int
    wall_time_s: float
    eta: float
    stages: list[dict]
    regions: dict[str, float]            # areas, units of L^2
    ray_alignment: float | None
    drops: list[DropMeasure]
    annulus: dict | None
    sensitivity: dict[str, float]        # quantity(10 eta) - quantity(eta), same units
    length_scale: float
    Y: float
    mesh_info: dict = field(default_factory=dict)
    diagnostics: list[str] = field(default_factory=list)
    problem: Any = field(default=None, repr=False)
    x: Any = field(default=None, repr=False)
    quadrature: dict | None = field(default=None, repr=False)

    def to_dict(self) -> dict[str, Any]:
        """SI: tensions N/m, lengths m, areas m^2, angles rad."""
        L, Y = self.length_scale, self.Y

        def ln(v):
            return None if v is None else float(v) * L

        drops = []
        for d in self.drops:
            ok = np.isfinite(d.L_I_dir) & np.isfinite(d.L_O_dir)
            drops.append({
                "index": d.index, "center": [c * L for c in d.center], "radius": d.radius * L,
                "T_I": d.T_I * Y, "T_O": d.T_O * Y,
                "T_method": f"in-plane equilibrium flux over a band of {d.flux_band * L:.3g} m "
                            "on each side of the contact line (domain integral of N with a "
                            "test field (1 - |r - R|/band)^3 e_r)",
                "T_I_trace": d.T_I_trace * Y, "T_O_trace": d.T_O_trace * Y, "phi": d.phi,
                "slope_jump": d.slope_wet - d.slope_dry,
                "phi_method": "slope jump atan<d_r zeta>_wet - atan<d_r zeta>_dry of the "
                              "one-sided traces on the contact-line edges",
                "hoop_wet": d.hoop_wet * Y, "hoop_dry": d.hoop_dry * Y,
                "wrinkled_zone": None if d.L_I is None else {
                    "L_I": ln(d.L_I), "L_O": ln(d.L_O),
                    "area": float(np.pi * np.mean(d.L_O_dir[ok] ** 2 - d.L_I_dir[ok] ** 2))
                    * L * L,
                    "criterion": "e2 + nu e1 < 0 (e1 > 0) of the strain, along rays from "
                                 "the drop centre, averaged over directions",
                    "per_direction": {"angle": d.angles[ok].tolist(),
                                      "L_I": (d.L_I_dir[ok] * L).tolist(),
                                      "L_O": (d.L_O_dir[ok] * L).tolist(),
                                      "reaches_edge": d.edge_dir[ok].tolist()}},
                "notes": list(d.notes)})
        ann = None
        if self.annulus is not None:
            ann = {k: (ln(v) if k in ("L", "L_min", "L_max") else v)
                   for k, v in self.annulus.items()}
        sens = {}
        for k, v in self.sensitivity.items():
            kind = k.split(".")[-1]
            sens[k] = v * (Y if kind in ("T_I", "T_O") else L if kind.startswith("L") else 1.0)
        return {"model": "relaxed membrane (tension field), no bending",
                "converged": self.converged, "dofs": self.dofs,
                "newton_iterations": self.newton_iterations,
                "wall_time_s": self.wall_time_s,
                "regularization": {"eta": self.eta, "stages": self.stages,
                                   "change_from_10_eta": sens},
                "regions": {k: v * L * L for k, v in self.regions.items()},
                "ray_alignment": self.ray_alignment, "drops": drops, "annulus": ann,
                "mesh": self.mesh_info, "diagnostics": list(self.diagnostics)}


def measure_all(problem, x, scene):
    q = problem.quadrature_fields(x)

    chi = wrinkle_indicator(problem, q)
    samp = P2Sampler(problem.basis_w, k=48)   # graded meshes: more centroid candidates

    def chi_sample(pts):
        return samp(chi, pts)

    dd = scene.drops_nd
    drops = [measure_drop(problem, x, q, chi_sample, k, d,
                          [(o.center, o.radius) for j, o in enumerate(dd) if j != k])
             for k, d in enumerate(dd)]
    ann = None
    if scene.is_annulus and not scene.has_drops:
        R_in = scene.inner_radius_nd
        ang, LI, LO, edge = zone_along_rays(chi_sample, problem.mesh, (0.0, 0.0),
                                            1.01 * R_in, r_start=R_in * (1 + 1e-3),
                                            dr=0.0025 * R_in)
        ok = np.isfinite(LO)
        ann = {"L": float(np.mean(LO[ok])) if ok.any() else None,
               "L_min": float(np.min(LO[ok])) if ok.any() else None,
               "L_max": float(np.max(LO[ok])) if ok.any() else None,
               "reaches_edge": bool(edge[ok].any()) if ok.any() else False}
    return q, drops, ann


def key_values(drops, ann) -> dict[str, float]:
    out = {}
    for d in drops:
        for k in ("T_I", "T_O", "phi", "L_I", "L_O"):
            v = getattr(d, k)
            if v is not None:
                out[f"drop{d.index + 1}.{k}"] = float(v)
    if ann is not None and ann.get("L") is not None:
        out["annulus.L"] = float(ann["L"])
    return out
