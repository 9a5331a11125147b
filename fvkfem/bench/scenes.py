"""The benchmark problems, their 1D references and the quantities compared.

Nondimensional throughout (as ``FvKProblem``): Y = E t = 1; lengths in units of the
contact-line radius R (drop) or of the plate radius a (plate). The 1D solver
(``fvkfem.theory.axisym_fvk``) takes SI-like inputs: E = 1/t, t = (12 (1-nu^2) D)^(1/2),
so that E t = 1 and E t^3/(12 (1-nu^2)) = D.

Drop scene (issue 4/6): centred drop R = 1, theta = 60 deg, gamma/Y = 1e-3, bendability
gamma R^2/B = 100 (D = 1e-5), sheet R_out = 4 R clamped after a pre-tension T_pre chosen
so that the far-field tension is tau_bar_inf = 1 (unwrinkled; ``finite_size``), slope free.

Clamped drop scene (issue 15, the NGSolve anchor's second scene, ``ClampedDropScene``):
centred drop R = 1, theta = 90 deg, gamma/Y = 1e-3, gamma R^2/B = 1e3 (D = 1e-6), R_out =
8 R pre-tensioned at T_pre/Y = 5e-3 and clamped, slope too.

Plate: clamped and held (u = w = dw/dn = 0 at r = a = 1), t = 0.01, nu = 0.3, uniform
pressure q with q a^4/(E t^4) = 100 (w0/t ~ 2.9: membrane-dominated large deflection).

Measured quantities (as ``tests/fem/test_vs_axisym.py``): w(0); T_I, T_O = angle-averaged
N_rr in the bands |r - 0.95| < 0.03 and |r - 1.05| < 0.03 (quadrature points in the band,
area weights). The references are the same band averages of the 1D N_rr (weight r dr), so
the comparison has no band-width bias.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from fvkfem.fem import (BoundaryConditions, DropLoad, FvKProblem, UniformPressure,
                        make_spaces)
from fvkfem.geometry import Circle, Disc, MeshSpec, build_mesh, default_spec, estimate
from fvkfem.theory import axisym_fvk as axi
from fvkfem.theory.axisym_fvk import clamped_plate_large_deflection
from fvkfem.theory.finite_size import SheetDrop, T_pre_from_T_inf

NU = 0.3
THETA_DEG = 60.0
BAND = 0.03
R_IN_PROBE, R_OUT_PROBE = 0.95, 1.05


def _E_t(D: float) -> tuple[float, float]:
    t = math.sqrt(12.0 * (1.0 - NU ** 2) * D)
    return 1.0 / t, t


@dataclass(frozen=True)
class DropScene:
    gamma: float = 1e-3          # gamma / Y
    bendability: float = 100.0   # gamma R^2 / B
    rho: float = 4.0             # R_out / R
    tau_bar: float = 1.0         # far-field tension / (gamma^2 Y sin^2 theta)^(1/3)
    theta_deg: float = THETA_DEG

    @property
    def D(self) -> float:
        return self.gamma / self.bendability

    @property
    def T_pre(self) -> float:
        return _drop_T_pre(self)

    def describe(self) -> dict:
        return {"gamma_over_Y": self.gamma, "bendability": self.bendability,
                "R_out_over_R": self.rho, "tau_bar_inf": self.tau_bar,
                "theta_deg": self.theta_deg, "D": self.D, "T_pre": self.T_pre,
                "nu": NU, "outer": "clamped (pre-tension), slope free"}


@lru_cache(maxsize=None)
def _drop_T_pre(s: DropScene) -> float:
    E, t = _E_t(s.D)
    sd = SheetDrop(E=E, t=t, nu=NU, gamma=s.gamma, theta_Y_deg=s.theta_deg, R=1.0, R_out=s.rho)
    return float(T_pre_from_T_inf(sd, s.tau_bar * sd.stress_scale))


@lru_cache(maxsize=None)
def drop_reference(s: DropScene = DropScene()) -> dict:
    """1D FvK-with-bending reference: w(0), band-averaged N_rr at 0.95 and 1.05."""
    E, t = _E_t(s.D)
    t0 = time.perf_counter()
    ref = axi.solve_axisym_fvk(axi.AxisymFvKProblem(
        E=E, t=t, nu=NU, R_out=s.rho, drop=axi.DropLoad(1.0, s.gamma, s.theta_deg),
        outer="clamped", T_pre=s.T_pre, slope="free"), rtol=1e-10)

    def band(r0):
        xg, wg = np.polynomial.legendre.leggauss(64)
        r = r0 + BAND * xg
        nrr = np.ravel(ref.fields(r)["N_rr"])
        return float(np.sum(wg * nrr * r) / np.sum(wg * r))

    return {"w0": float(ref.center_deflection), "T_I": band(R_IN_PROBE),
            "T_O": band(R_OUT_PROBE), "T_I_edge": float(ref.T_I), "T_O_edge": float(ref.T_O),
            "ell_star": float(ref.ell_star), "wall_time_s": time.perf_counter() - t0,
            "converged": bool(ref.converged)}


@dataclass(frozen=True)
class PlateScene:
    t: float = 0.01
    load: float = 100.0          # q a^4 / (E t^4)

    @property
    def E(self) -> float:
        return 1.0 / self.t

    @property
    def D(self) -> float:
        return self.E * self.t ** 3 / (12.0 * (1.0 - NU ** 2))

    @property
    def q(self) -> float:
        return self.load * self.E * self.t ** 4

    def describe(self) -> dict:
        return {"a": 1.0, "t": self.t, "E": self.E, "nu": NU, "q": self.q,
                "q_a4_over_E_t4": self.load, "D": self.D,
                "bc": "clamped and held: u = w = dw/dn = 0 at r = a"}


@lru_cache(maxsize=None)
def plate_reference(s: PlateScene = PlateScene()) -> dict:
    t0 = time.perf_counter()
    ref = clamped_plate_large_deflection(s.E, s.t, NU, 1.0, s.q, rtol=1e-10)  # = 1e-11 to 2e-14
    return {"w0": float(ref.center_deflection), "w0_over_t": abs(ref.center_deflection) / s.t,
            "wall_time_s": time.perf_counter() - t0, "converged": bool(ref.converged)}


# ------------------------------------------------------------------ meshes
def drop_geometry(s: DropScene = DropScene()):
    return Disc(R_out=s.rho, circles=[Circle((0.0, 0.0), 1.0)])


def drop_spec(s: DropScene = DropScene(), refinement: float = 1.0):
    """Physics-based sizes (``default_spec``) with l* = (D / T_I)^(1/2) of the reference."""
    ell_bc = math.sqrt(s.D / s.gamma)
    ell_star = math.sqrt(s.D / drop_reference(s)["T_I_edge"])
    return default_spec(R_out=s.rho, ell_bc=ell_bc, ell_star=ell_star, refinement=refinement)


def drop_refinement_for(target_dofs: float, s: DropScene = DropScene(),
                        element: str = "morley") -> float:
    """Refinement factor whose estimated DOF count (``geometry.estimate``) is target_dofs."""
    g, sp1 = drop_geometry(s), drop_spec(s)
    r = 1.0
    for _ in range(4):        # vertices ~ r^2 (up to the fixed-size terms): fixed point
        n = estimate(g, sp1.refined(r)).dofs(w="p2" if element == "hhj" else element)
        r *= math.sqrt(target_dofs / n)
    return r


def build_drop_mesh(s: DropScene = DropScene(), refinement: float = 1.0):
    """(mesh, gmsh wall time); no on-disk cache (the gmsh time is what we measure)."""
    b = build_mesh(drop_geometry(s), drop_spec(s, refinement), cache=False)
    return b.mesh, b.build_time_s


def build_plate_mesh(h: float, outer_polygon: str = "inscribed"):
    b = build_mesh(Disc(R_out=1.0), MeshSpec(h_far=h, outer_polygon=outer_polygon), cache=False)
    return b.mesh, b.build_time_s


# ------------------------------------------------------------------ problems
def drop_problem(mesh, s: DropScene = DropScene(), element: str = "morley"):
    return FvKProblem(mesh, Y=1.0, nu=NU, D=s.D,
                      loads=[DropLoad(1.0, gamma=s.gamma, theta=math.radians(s.theta_deg))],
                      bc=BoundaryConditions("clamped", pretension=s.T_pre), element=element)


def plate_problem(mesh, s: PlateScene = PlateScene(), element: str = "morley"):
    return FvKProblem(mesh, Y=1.0, nu=NU, D=s.D, loads=[UniformPressure(s.q)],
                      bc=BoundaryConditions("clamped", pretension=0.0, slope="clamped"),
                      element=element)


# ------------------------------------------------------------------ the clamped drop scene
@dataclass(frozen=True)
class ClampedDropScene:
    """The anchor's drop scene (issue 15): a centred drop R = 1, gamma/Y = 1e-3,
    theta = 90 deg, bendability eps^-1 = gamma R^2 / B = 1e3 (D = 1e-6), on a disc of
    R_out = 8 R pre-tensioned at T_pre/Y = 5e-3 and then clamped, slope too
    (u = (1 - nu) T_pre / Y x, w = dw/dn = 0 at r = R_out; ``fem.boundary``).
    ``R_si``: the contact radius in metres used to quote w(0) in m (1 mm, as the
    quickstart's drop: w(0) [m] = w(0)/R * R_si)."""

    gamma: float = 1e-3          # gamma / Y
    bendability: float = 1e3     # gamma R^2 / B
    rho: float = 8.0             # R_out / R
    T_pre: float = 5e-3          # T_pre / Y
    theta_deg: float = 90.0
    R_si: float = 1e-3           # [m], only to quote w(0) in metres

    @property
    def D(self) -> float:
        return self.gamma / self.bendability

    @property
    def slope(self) -> str:
        return "clamped"

    def describe(self) -> dict:
        return {"gamma_over_Y": self.gamma, "bendability": self.bendability,
                "R_out_over_R": self.rho, "T_pre_over_Y": self.T_pre,
                "theta_deg": self.theta_deg, "D": self.D, "nu": NU,
                "outer": "clamped after the pre-tension, slope clamped (w = dw/dn = 0)"}


@lru_cache(maxsize=None)
def clamped_drop_reference(s: ClampedDropScene = ClampedDropScene()) -> dict:
    """1D FvK-with-bending reference (``theory.axisym_fvk``, rtol 1e-10): w(0), the band
    averages of N_rr at 0.95 (T_I) and 1.05 (T_O), and w(0) in metres for R = R_si."""
    E, t = _E_t(s.D)
    t0 = time.perf_counter()
    ref = axi.solve_axisym_fvk(axi.AxisymFvKProblem(
        E=E, t=t, nu=NU, R_out=s.rho, drop=axi.DropLoad(1.0, s.gamma, s.theta_deg),
        outer="clamped", T_pre=s.T_pre, slope="clamped"), rtol=1e-10)
    return {"w0": float(ref.center_deflection), "T_I": _band_average(ref, R_IN_PROBE),
            "T_O": _band_average(ref, R_OUT_PROBE), "T_I_edge": float(ref.T_I),
            "T_O_edge": float(ref.T_O), "ell_star": float(ref.ell_star),
            "w0_m": float(ref.center_deflection) * s.R_si,
            "wall_time_s": time.perf_counter() - t0, "converged": bool(ref.converged)}


def _band_average(ref, r0: float, band: float = BAND) -> float:
    """Area average of the 1D N_rr over |r - r0| < band (weight r dr; 64 Gauss points)."""
    xg, wg = np.polynomial.legendre.leggauss(64)
    r = r0 + band * xg
    nrr = np.ravel(ref.fields(r)["N_rr"])
    return float(np.sum(wg * nrr * r) / np.sum(wg * r))


def clamped_drop_spec(s: ClampedDropScene = ClampedDropScene(), refinement: float = 1.0,
                      ell_star: float | None = None, tolerance: float | None = None,
                      element: str = "morley"):
    """fvkfem's physics-based sizes (``default_spec``, outer boundary layer refined for the
    clamped slope) with l* = (D / T_I)^(1/2) of the 1D reference (or ``ell_star``); with
    ``tolerance`` the sizes of ``discretization.tolerance`` for ``element`` (the calibrated
    error model, :mod:`fvkfem.geometry.accuracy`: stretched layers along the contact line
    and the clamped edge for HHJ and Argyris)."""
    ell_bc = math.sqrt(s.D / s.gamma)
    if ell_star is None:
        ell_star = clamped_drop_reference(s)["ell_star"]
    return default_spec(R_out=s.rho, ell_bc=ell_bc, ell_star=ell_star, refinement=refinement,
                        clamped_slope=True, tolerance=tolerance, element=element)


def build_clamped_drop_mesh(s: ClampedDropScene = ClampedDropScene(),
                            refinement: float = 1.0, ell_star: float | None = None,
                            tolerance: float | None = None, element: str = "morley"):
    """(mesh, gmsh wall time); no on-disk cache (the gmsh time is what we measure)."""
    b = build_mesh(Disc(R_out=s.rho, circles=[Circle((0.0, 0.0), 1.0)]),
                   clamped_drop_spec(s, refinement, ell_star, tolerance, element), cache=False)
    return b.mesh, b.build_time_s


def clamped_drop_problem(mesh, s: ClampedDropScene = ClampedDropScene(),
                         element: str = "morley"):
    """The scene's FvKProblem with the loads ``fvkfem run`` builds
    (:func:`fvkfem.workflow.problem.scene_loads`): the drop's pressure balances the line
    force on the chord polygon (``DropLoad(balance=True)``; without it the polygon's net
    vertical force O((h/R)^2) dominates the error of w(0))."""
    return FvKProblem(mesh, Y=1.0, nu=NU, D=s.D,
                      loads=[DropLoad(1.0, gamma=s.gamma, theta=math.radians(s.theta_deg),
                                      balance=True)],
                      bc=BoundaryConditions("clamped", pretension=s.T_pre, slope="clamped"),
                      element=element)


# ------------------------------------------------------------------ measured quantities
def w_center(P, x) -> float:
    """w at the origin: the element's own polynomial there (``basis_w.probes``), or the
    vertex value if the origin is a vertex; the conforming companion as a fallback."""
    d = np.linalg.norm(P.mesh.p, axis=0)
    if d.min() < 1e-12:
        return P.w_at_vertex(x)
    _, w = P.split(x)
    try:
        return float((P.basis_w.probes(np.zeros((2, 1))) @ w)[0])
    except Exception:   # global elements without probes support
        return float(P.w_at_points(x, np.zeros((2, 1)))[0])


def radial_stress_band(P, x, radius: float, band: float = BAND) -> float:
    """Angle-averaged N_rr over |r - radius| < band (as tests/fem/test_vs_axisym.py)."""
    f = P.fields(x)
    X = P.basis_u.mapping.F(P.basis_u.X)
    r = np.sqrt(X[0] ** 2 + X[1] ** 2)
    er = X / np.maximum(r, 1e-300)
    srr = np.einsum("i...,ij...,j...->...", er, f.N, er)
    sel = np.abs(r - radius) < band
    return float(np.average(srr[sel], weights=P.basis_u.dx[sel]))


def drop_quantities(P, x) -> dict:
    return {"w0": w_center(P, x), "T_I": radial_stress_band(P, x, R_IN_PROBE),
            "T_O": radial_stress_band(P, x, R_OUT_PROBE)}


def rel_errors(values: dict, ref: dict) -> dict:
    return {k: abs(values[k] - ref[k]) / abs(ref[k]) for k in values if k in ref}


def element_available(element: str) -> tuple[bool, str]:
    """Whether ``FvKProblem(element=...)`` works now (Argyris is being added)."""
    from skfem import MeshTri

    try:
        make_spaces(MeshTri.init_circle(1), element)
        return True, ""
    except Exception as exc:
        return False, f"{type(exc).__name__}: {exc}"
