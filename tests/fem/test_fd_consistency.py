"""Finite-difference checks: energy -> residual -> tangent, and parameter derivatives.

Central differences on a small random, strongly nonlinear state (|grad w| ~ 0.3, so the
1/2 grad w (x) grad w strain is comparable to sym grad u). Truncation error is O(h^2);
with h = 1e-5 relative to the state the expected relative error is ~1e-9, we assert 1e-6.
"""

import numpy as np
import pytest
from skfem import MeshTri

from _meshes import annulus, disc_with_circle
from fvkfem.fem import BoundaryConditions, DropLoad, FvKProblem, UniformPressure


def _configs():
    yield "clamped-pressure", lambda: FvKProblem(
        MeshTri.init_circle(2), Y=1.0, nu=0.3, D=2e-2, loads=[UniformPressure(3e-2)],
        bc=BoundaryConditions("clamped", pretension=1e-2, slope="free"))
    yield "clamped-slope", lambda: FvKProblem(
        MeshTri.init_circle(2), Y=2.0, nu=0.25, D=1e-2, loads=[UniformPressure(1e-2)],
        bc=BoundaryConditions("clamped", pretension=2e-2, slope="clamped"))
    yield "load-drop", lambda: FvKProblem(
        disc_with_circle(1.0, 2.0, 0.35), Y=1.0, nu=0.4, D=1e-3,
        loads=[DropLoad(1.0, gamma=1e-2, theta=1.1)],
        bc=BoundaryConditions("load", tension=2e-2))
    yield "annulus", lambda: FvKProblem(
        annulus(1.0, 2.5, 0.4), Y=1.0, nu=0.3, D=1e-3,
        bc=BoundaryConditions("load", tension=1e-2, inner="load", inner_tension=3e-2))


    yield "hhj-clamped-slope", lambda: FvKProblem(
        MeshTri.init_circle(2), Y=1.0, nu=0.3, D=2e-2, loads=[UniformPressure(3e-2)],
        bc=BoundaryConditions("clamped", pretension=1e-2, slope="clamped"), element="hhj")
    yield "hhj-load-drop", lambda: FvKProblem(
        disc_with_circle(1.0, 2.0, 0.35), Y=1.0, nu=0.4, D=1e-3,
        loads=[DropLoad(1.0, gamma=1e-2, theta=1.1)],
        bc=BoundaryConditions("load", tension=2e-2), element="hhj")
    yield "hhj-annulus", lambda: FvKProblem(
        annulus(1.0, 2.5, 0.4), Y=1.0, nu=0.3, D=1e-3,
        bc=BoundaryConditions("load", tension=1e-2, inner="load", inner_tension=3e-2),
        element="hhj")


CONFIGS = list(_configs())


def _random_state(P, seed=0):
    rng = np.random.default_rng(seed)
    x = P.initial_state()
    du = 1e-2 * rng.standard_normal(P.n)
    # larger amplitude on the w DOFs: grad w ~ 0.3
    is_w = P.free_dofs >= P.Nu
    du[is_w] *= 10.0
    return x + du, rng


@pytest.mark.parametrize("name,make", CONFIGS, ids=[c[0] for c in CONFIGS])
def test_energy_residual_tangent(name, make):
    P = make()
    x, rng = _random_state(P)
    r, K = P.residual_and_tangent(x)
    assert np.all(np.isfinite(r))
    for _ in range(3):
        d = rng.standard_normal(P.n)
        d /= np.linalg.norm(d)
        h = 1e-5 * max(1.0, np.linalg.norm(x))
        fd_e = (P.energy(x + h * d) - P.energy(x - h * d)) / (2 * h)
        assert abs(fd_e - r @ d) <= 1e-6 * max(abs(r @ d), 1e-3 * np.linalg.norm(r)), name
        fd_r = (P.residual(x + h * d) - P.residual(x - h * d)) / (2 * h)
        Kd = K @ d
        assert np.linalg.norm(fd_r - Kd) <= 1e-6 * np.linalg.norm(Kd), name
    # exact tangent is symmetric
    assert abs(K - K.T).max() <= 1e-12 * abs(K).max()


@pytest.mark.parametrize("name,make", CONFIGS, ids=[c[0] for c in CONFIGS])
def test_parameter_derivatives(name, make):
    P = make()
    x, _ = _random_state(P, seed=1)
    for pname, value in P.params.items():
        h = 1e-6 * max(abs(value), 1e-3)
        P.set_param(pname, value + h)
        rp = P.residual(x)
        P.set_param(pname, value - h)
        rm = P.residual(x)
        P.set_param(pname, value)
        fd = (rp - rm) / (2 * h)
        an = P.d_residual_d_param(x, pname)
        scale = max(np.linalg.norm(an), 1e-12)
        assert np.linalg.norm(fd - an) <= 1e-6 * scale + 1e-10, (name, pname)
        if pname in ("D", "load_factor") or pname in {lv.param for lv in P.load_vectors}:
            assert np.linalg.norm(an) > 0, (name, pname)


def test_probes_and_quadrature_fields():
    P = FvKProblem(MeshTri.init_circle(3), D=1e-2, loads=[UniformPressure(1e-3)],
                   bc=BoundaryConditions("clamped", pretension=1e-2))
    x, _ = _random_state(P)
    k = 7
    pt = P.mesh.p[:, [k]]
    assert P.w_at_points(x, pt)[0] == pytest.approx(P.w_at_vertex(x, pt[:, 0]), abs=1e-14)
    q = P.quadrature_fields(x)
    # membrane energy from the exported fields equals the problem's
    em = 0.5 * np.sum(np.einsum("ij...,ij...->...", q["N"], q["eps"]) * q["dx"])
    assert em == pytest.approx(P.energy_parts(x)["membrane"], rel=1e-12)
