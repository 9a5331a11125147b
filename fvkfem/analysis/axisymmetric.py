"""Axisymmetric states of a scene and their per-m stability.

Bridges a :class:`~fvkfem.case.scene.Scene` to the 1D references of the theory package:

* :func:`axisym_problem` — the 1D full FvK problem (single centred drop, or a plate);
* :func:`base_state` — the nondimensional base state (lengths / L, stresses / S) that
  :mod:`fvkfem.theory.fourier_stability` analyses, from a 1D solution or, for the Lamé
  annulus, from the closed-form stress field (w₀ = 0);
* :func:`scan_modes` — λ_min(m) over a range of m, with a stated default range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fvkfem.case.scene import Scene
from fvkfem.errors import InputError
from fvkfem.theory.axisym_fvk import AxisymFvKProblem, AxisymSolution, DropLoad
from fvkfem.theory.closed_forms import lame_annulus
from fvkfem.theory.fourier_stability import (AxisymmetricState, FourierStability,
                                             fourier_stability, graded_nodes)


def axisym_problem(scene: Scene, *, bending_modulus: float | None = None) -> AxisymFvKProblem:
    """The 1D problem of a scene with one centred drop (or none, no hole).

    ``bending_modulus`` overrides B (continuation in bendability) by changing the
    thickness at fixed Y = E t: t' = t (B'/B)^{1/2}, E' = Y/t'.
    """
    if scene.is_annulus:
        raise InputError("the 1D FvK solver has no annulus; use the Lamé base state",
                         path="sheet.inner_radius", value=scene.inner_radius,
                         allowed="null for the 1D solver")
    if not scene.is_axisymmetric:
        raise InputError("the axisymmetric model needs one drop centred on the sheet (or none)",
                         path="drops", value=f"{scene.n_drops} drop(s)",
                         allowed="zero drops, or one drop at center [0, 0]")
    E, t = scene.young_modulus, scene.thickness
    if bending_modulus is not None:
        Y = E * t
        t = t * math.sqrt(bending_modulus / scene.B)
        E = Y / t
    drop = None
    if scene.has_drops:
        drop = DropLoad(scene.drop_radius, scene.gamma, scene.contact_angle)
    kw = dict(T_pre=scene.outer_tension) if scene.outer_bc == "clamped" else \
        dict(T_edge=scene.outer_tension)
    return AxisymFvKProblem(E=E, t=t, nu=scene.nu, R_out=scene.outer_radius, drop=drop,
                            q=scene.pressure, outer=scene.outer_bc, slope=scene.slope_bc, **kw)


@dataclass(frozen=True)
class Units:
    """Length L [m] and stress S [N/m] used to nondimensionalise a base state."""

    L: float
    S: float


def base_state(scene: Scene, solution: AxisymSolution | None = None,
               units: Units | None = None) -> AxisymmetricState:
    """Nondimensional base state: from ``solution`` (1D FvK) or the Lamé field (annulus)."""
    U = units or Units(scene.length_scale, scene.stress_scale)
    Yh = scene.Y / U.S
    if scene.is_annulus:
        if scene.has_drops or scene.has_pressure:
            raise InputError("Fourier stability of an annulus needs an unloaded annulus "
                             "(no drops, no pressure)", path="drops", value=scene.n_drops)
        r_in, r_out = scene.inner_radius / U.L, scene.outer_radius / U.L
        T_in, T_out = scene.inner_tension / U.S, scene.outer_tension / U.S
        D = scene.B / (U.S * U.L**2)

        lame = lame_annulus(T_in, T_out, r_in, r_out)
        srr, stt = lame.sigma_rr, lame.sigma_tt

        ell = math.sqrt(D / max(T_in, T_out))
        return AxisymmetricState(srr, stt, lambda r: np.zeros_like(r), Y=Yh, D=D,
                                 nu=scene.nu, r_out=r_out, r_in=r_in,
                                 inplane_outer=scene.outer_bc, slope_outer=scene.slope_bc,
                                 breakpoints=(r_in,), h_break=(ell / 3,))
    if solution is None:
        raise InputError("base_state needs the 1D solution for a sheet without hole")
    p = solution.problem
    R = p.drop.R if p.drop is not None else None
    D = p.B / (U.S * U.L**2)

    def prof(key: str, scale: float):
        def f(r):
            rs = np.asarray(r, float) * U.L
            if R is None:
                return solution.fields(rs)[key] / scale
            out = np.empty_like(rs)
            wet = rs <= R
            if wet.any():
                out[wet] = solution.fields(rs[wet], side=-1)[key] / scale
            if (~wet).any():
                out[~wet] = solution.fields(rs[~wet], side=+1)[key] / scale
            return out
        return f

    ell = solution.ell_star / U.L
    bps = (R / U.L,) if R is not None else ()
    return AxisymmetricState(prof("N_rr", U.S), prof("N_tt", U.S), prof("dw", 1.0),
                             Y=Yh, D=D, nu=p.nu, r_out=p.R_out / U.L,
                             inplane_outer=p.outer, slope_outer=p.slope,
                             breakpoints=bps, h_break=tuple(ell / 4 for _ in bps))


def default_m_range(scene: Scene) -> range:
    """m = 0 .. m_max with m_max = max(24, 2.5·7(R/ℓ_bc)^{1/2}) (design estimate of N, ×2.5)."""
    if scene.ell_bc:
        n_est = 7.0 * math.sqrt(scene.length_scale / scene.ell_bc)
        return range(0, int(min(400, max(24, 2.5 * n_est))) + 1)
    return range(0, 25)


def scan_modes(state: AxisymmetricState, m_values=None, *, h_max: float | None = None,
               scene: Scene | None = None) -> FourierStability:
    """λ_min(m) for each m; the r-mesh is graded to the boundary layers of ``state``."""
    if m_values is None:
        m_values = default_m_range(scene) if scene is not None else range(0, 25)
    span = state.r_out - state.r_in
    edge = min(state.h_break) if state.h_break else span / 200
    nodes = graded_nodes(state.r_in, state.r_out, state.breakpoints, state.h_break,
                         h_max=h_max or span / 150, growth=1.08,
                         h_edge=max(edge, span / 2000))
    return fourier_stability(state, list(m_values), nodes=nodes)
