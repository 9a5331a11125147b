"""Lamé annulus below the wrinkling threshold: flat, load-controlled on both edges.

sigma_rr = A + B/r^2, sigma_tt = A - B/r^2 with sigma_rr(R_in) = T_in, sigma_rr(R_out) = T_out.
tau = T_in/T_out = 1.2 < tau_c = 2 R_out^2/(R_in^2 + R_out^2) = 1.8 (R_in = 1, R_out = 3),
so the hoop stress is tensile everywhere and the flat state is stable (tangent SPD).
Checks: stress field (relative L2 error and its h-rate), w = 0, zero reactions at the
rigid-mode pins (self-equilibrated load), and positive definiteness by PARDISO inertia.
Above the threshold with small D the flat state must be unstable (negative pivots).
"""

import numpy as np
import pytest

from _meshes import annulus
from fvkfem.fem import BoundaryConditions, FvKProblem
from fvkfem.numerics.linear import LinearSolver, available_backends
from fvkfem.numerics.newton import newton

R_IN, R_OUT, NU = 1.0, 3.0, 0.3


def lame(r, T_in, T_out):
    B = (T_in - T_out) / (1 / R_IN ** 2 - 1 / R_OUT ** 2)
    A = T_out - B / R_OUT ** 2
    return A + B / r ** 2, A - B / r ** 2


def _solve(h, T_in, T_out, D=1e-3, element="morley"):
    P = FvKProblem(annulus(R_IN, R_OUT, h), Y=1.0, nu=NU, D=D,
                   bc=BoundaryConditions("load", tension=T_out, inner="load",
                                         inner_tension=T_in), element=element)
    res = newton(P, P.initial_state())
    return P, res


def _stress_error(P, x, T_in, T_out):
    f = P.fields(x)
    X = P.basis_u.mapping.F(P.basis_u.X)          # (2, ne, nq)
    r = np.sqrt(X[0] ** 2 + X[1] ** 2)
    er = X / r
    srr = np.einsum("i...,ij...,j...->...", er, f.N, er)
    et = np.array([-er[1], er[0]])
    stt = np.einsum("i...,ij...,j...->...", et, f.N, et)
    srr_ex, stt_ex = lame(r, T_in, T_out)
    dx = P.basis_u.dx
    num = np.sum(((srr - srr_ex) ** 2 + (stt - stt_ex) ** 2) * dx)
    den = np.sum((srr_ex ** 2 + stt_ex ** 2) * dx)
    return np.sqrt(num / den), stt.min()


def test_lame_stress_field():
    T_out, T_in = 1e-2, 1.2e-2
    hs, errs = [], []
    for h in (0.5, 0.25, 0.125):
        P, res = _solve(h, T_in, T_out)
        assert res.converged and res.iterations <= 3
        x = res.x
        u, w = P.split(x)
        assert np.abs(w).max() < 1e-12
        # pins carry no load: the traction load is self-equilibrated on the polygon
        assert np.abs(P.pin_reactions(x)).max() < 1e-12 * T_out
        err, stt_min = _stress_error(P, x, T_in, T_out)
        assert stt_min > 0
        hs.append(P.mesh.param())
        errs.append(err)
    rate = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    print(f"Lame: h={np.round(hs, 4)}, rel L2 stress error={errs}, rate={rate:.2f}")
    assert rate > 1.7
    assert errs[-1] < 1e-3


@pytest.mark.skipif("pardiso" not in available_backends(), reason="needs inertia (PARDISO)")
@pytest.mark.parametrize("element", ["morley", "hhj"])
def test_lame_stability_by_inertia(element):
    T_out = 1e-2
    # below threshold: SPD tangent (HHJ: exactly inertia_offset negative pivots)
    P, res = _solve(0.3, 1.2 * T_out, T_out, D=1e-6, element=element)
    f = LinearSolver("pardiso").factorize(P.tangent(res.x))
    off = P.inertia_offset
    assert (off == 0) == (element == "morley")
    assert f.inertia == (P.n - off, off)
    # far above threshold (tau = 4 > tau_c = 1.8) with a small bending modulus: unstable
    P, res = _solve(0.3, 4.0 * T_out, T_out, D=1e-6, element=element)
    f = LinearSolver("pardiso").factorize(P.tangent(res.x))
    assert f.inertia[1] - P.inertia_offset > 0
