"""Newton on the FvK problem: quadratic convergence, typed failure, load stepping, the
scaled parameter view of the continuation drivers."""

import numpy as np
import pytest
from skfem import MeshTri

from fvkfem.errors import ConvergenceError
from fvkfem.fem import BoundaryConditions, FvKProblem, UniformPressure
from fvkfem.numerics.context import Observer, SolverContext
from fvkfem.numerics.continuation import (ParameterRange, ParameterView, arclength_corrector,
                                          branch_tangent, natural_parameter)
from fvkfem.numerics.newton import newton


def _plate(q, D=1e-3, T=0.0, n=3):
    # clamped and held (u = 0) plate: large deflection when q a^4/(D) >> w/t ...
    return FvKProblem(MeshTri.init_circle(n), Y=1.0, nu=0.3, D=D, loads=[UniformPressure(q)],
                      bc=BoundaryConditions("clamped", pretension=T, slope="clamped"))


def test_quadratic_convergence_large_deflection():
    # D = 1e-5 <-> t = (12 D / Y)^1/2 = 0.011 a; q a^4/(E t^4) = 150: w0/t ~ 3.5,
    # far from the linear plate (w0 = q/(64 D) = 0.31 a)
    P = _plate(q=2e-4, D=1e-5)
    res = newton(P, P.initial_state(), rtol=1e-12)
    rn = np.array(res.residual_norms)
    assert res.converged
    w0 = P.w_at_vertex(res.x)
    assert -0.3 * 2e-4 / (64 * 1e-5) < w0 < -0.02
    # quadratic terminal convergence: from |R| < 1e-1 |R0| to 1e-12 |R0| in <= 3 steps,
    # and each of those steps at least squares the relative residual (up to a constant)
    k = int(np.nonzero(rn < 1e-1 * rn[0])[0][0])
    assert len(rn) - 1 - k <= 3
    rel = rn[k:] / rn[0]
    for a, b in zip(rel, rel[1:]):
        assert b <= max(50 * a ** 2, 1e-12)
    assert res.iterations <= 8
    assert np.linalg.norm(P.residual(res.x)) <= 1e-10 * np.linalg.norm(P.external_force())


def test_energy_line_search_reaches_same_state():
    P = _plate(q=2e-4, D=1e-5, n=2)
    a = newton(P, P.initial_state(), line_search="residual")
    b = newton(P, P.initial_state(), line_search="energy")
    assert np.allclose(a.x, b.x, atol=1e-9)
    e = [h["energy"] for h in b.history[1:]]
    assert all(e2 <= e1 + 1e-14 for e1, e2 in zip(e, e[1:]))
    assert b.iterations < a.iterations      # energy merit is the better globalisation here


def test_failure_raises_convergence_error():
    P = _plate(q=2e-4, D=1e-5)
    with pytest.raises(ConvergenceError) as info:
        newton(P, P.initial_state(), max_iter=2)
    assert info.value.iterations == 2
    assert info.value.residual > 0 and np.isfinite(info.value.residual)


def test_load_stepping_and_callback():
    P = _plate(q=2e-2, D=1e-6, n=2)  # very large deflection (w0/t ~ 20) from a flat start
    with pytest.raises(ConvergenceError):
        newton(P, P.initial_state(), max_iter=5)
    seen = []

    class Steps(Observer):
        def on_step(self, step, x, state):
            seen.append(step)

    res = natural_parameter(P, P.initial_state(), SolverContext(observers=[Steps()]),
                            param="load_factor", start=0.0, target=1.0, first_step=1e-3,
                            max_iter=6)
    assert len(seen) >= 2
    assert P.get_param("load_factor") == 1.0
    assert seen and seen[-1]["load_factor"] == 1.0
    assert np.linalg.norm(P.residual(res.x)) <= 1e-9 * np.linalg.norm(P.external_force())
    # the same answer by a direct (if converging) Newton from the stepped solution
    r2 = newton(P, res.x)
    assert r2.iterations <= 1


@pytest.mark.parametrize("log_spacing", [False, True])
def test_parameter_view_arclength_step_lands_on_the_branch(log_spacing):
    """One bordered arclength step of the scaled view (T_pre from 1e-2 to 2e-2, μ ∈ [0, 1])
    ends on the equilibrium branch: a direct Newton at the λ it reached gives the same
    state (reference: that direct solve), in few corrector iterations (exact ∂R/∂λ)."""
    P = _plate(q=2e-4, D=1e-5, n=2)
    P.set_param("T_pre", 1e-2)
    x0 = newton(P, P.initial_state()).x
    rng = ParameterRange(1e-2, 2e-2, log_spacing)
    view = ParameterView(P, "T_pre", range=rng, sigma=float(np.linalg.norm(x0)))
    y0 = x0 / view.sigma
    yd, md = branch_tangent(view, y0, 0.0, None)
    assert md > 0                                   # oriented: λ increases
    h = 0.3
    y1, mu1, it, _ = arclength_corrector(view, y0 + h * yd, h * md, y0, 0.0, yd, md, h,
                                         tol=1e-11, max_iter=10)
    assert it <= 6 and 0.0 < mu1 < 1.0
    assert yd @ (y1 - y0) + md * mu1 == pytest.approx(h, rel=1e-9)   # on the arclength
    P.set_param("T_pre", rng.lam(mu1))
    ref = newton(P, view.sigma * y1).x
    assert np.allclose(view.sigma * y1, ref, atol=1e-9 * np.abs(ref).max())
    M = P.mass_matrix()
    assert M.shape == (P.n, P.n) and abs(M - M.T).max() < 1e-15


class _Jittered:
    """r(x) = x − 1 + δ·ξ(x), ξ pseudo-random in x (a deterministic function of its bits):
    a residual with a round-off-like floor of size δ and no exact root."""

    def __init__(self, n: int, delta: float):
        import scipy.sparse as sp

        self.n, self.delta, self.K = n, delta, sp.identity(n, format="csr")

    def residual(self, x):
        import hashlib

        seed = int.from_bytes(hashlib.sha256(x.tobytes()).digest()[:8], "little")
        return x - 1.0 + self.delta * np.random.default_rng(seed).standard_normal(x.size)

    def tangent(self, x):
        return self.K


@pytest.mark.parametrize("delta, accepted", [(1e-12, True), (1e-9, False)])
def test_residual_floor_accepted_only_just_above_tolerance(delta, accepted):
    """tol ≈ 1.1e-13 here: a floor at 1e-12 (< 100 tol) that Newton cannot go below is
    accepted and marked; a floor at 1e-9 is a failure, not a convergence."""
    from fvkfem.errors import ConvergenceError

    P = _Jittered(50, delta)
    x0 = np.zeros(50)
    if accepted:
        res = newton(P, x0, rtol=1e-14, atol=1e-13, line_search=None, max_iter=30)
        assert res.converged and res.history[-1].get("floor") is True
        assert res.residual_norm <= 100 * (1e-13 + 1e-14 * np.sqrt(50))
        assert res.iterations <= 8
        assert np.abs(res.x - 1.0).max() < 1e-11
    else:
        with pytest.raises(ConvergenceError):
            newton(P, x0, rtol=1e-14, atol=1e-13, line_search=None, max_iter=30)


class _WrongTangent:
    """R(x) = x - 1 (n unknowns) with a tangent 1e-6 times its size, of the wrong sign
    (``sign`` = -1: the step points away from the root, a residual line search) or the
    right one (+1: a descent direction of the energy, so the energy line search is used,
    but 1e6 times too long). Either way every fraction down to 2^-12 raises |R| by orders
    of magnitude."""

    def __init__(self, sign, n=5):
        import scipy.sparse as sp
        self.K = sign * 1e-6 * sp.identity(n, format="csr")

    def residual(self, x):
        return x - 1.0

    def tangent(self, x):
        return self.K

    def energy(self, x):
        return float(0.5 * np.sum((x - 1.0) ** 2))


@pytest.mark.parametrize("line_search, sign, mode", [("residual", -1.0, "residual"),
                                                     ("energy", -1.0, "residual"),
                                                     ("energy", 1.0, "energy")])
def test_a_diverging_direction_fails_fast(line_search, sign, mode):
    """Fail fast: a failed line search whose best trial is > 10x the current |R| ends
    Newton at the first iteration with a ConvergenceError naming it (it used to go on
    from the worse point for the remaining iterations)."""
    P = _WrongTangent(sign)
    r0 = P.residual(np.zeros(5))
    dx = -(1.0 / (sign * 1e-6)) * r0
    assert (float(r0 @ dx) < 0) == (mode == "energy")      # which search the step meets
    with pytest.raises(ConvergenceError, match="no fraction of the step lowers") as info:
        newton(P, np.zeros(5), line_search=line_search, max_iter=30)
    assert info.value.iterations == 1
    assert info.value.residual == pytest.approx(np.sqrt(5.0))
