"""Shifted-Newton energy minimisation: from the unstable flat Lamé annulus to a stable
wrinkled state (tau = T_in/T_out = 2.5 > tau_c = 1.8 for R_out/R_in = 3)."""

import os
import sys

import numpy as np
import pytest
import scipy.sparse as sp

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(__file__)), "fem"))
from _meshes import annulus  # noqa: E402

from fvkfem.fem import BoundaryConditions, FvKProblem  # noqa: E402
from fvkfem.numerics.linear import LinearSolver, available_backends  # noqa: E402
from fvkfem.errors import ConvergenceError  # noqa: E402
from fvkfem.numerics.descent import (DESCENT_ATOL, DESCENT_RTOL, descend,  # noqa: E402
                                     descend_after_newton, minimize_energy, newton_prefix)
from fvkfem.numerics.newton import newton  # noqa: E402

pytestmark = pytest.mark.skipif("pardiso" not in available_backends(),
                                reason="needs PARDISO inertia")


def test_flat_unstable_annulus_wrinkles():
    T_out = 1e-2
    P = FvKProblem(annulus(1.0, 3.0, 0.4), Y=1.0, nu=0.3, D=1e-5,
                   bc=BoundaryConditions("load", tension=T_out, inner="load",
                                         inner_tension=2.5 * T_out))
    flat = newton(P, P.initial_state())
    assert np.abs(P.split(flat.x)[1]).max() < 1e-12       # Newton keeps the flat state
    assert LinearSolver("pardiso").factorize(P.tangent(flat.x)).inertia[1] > 0
    rng = np.random.default_rng(0)
    x0 = flat.x.copy()
    iw = P.free_dofs >= P.Nu
    x0[iw] += 1e-4 * rng.standard_normal(iw.sum())
    res = minimize_energy(P, x0, max_iter=150)
    assert res.converged
    assert res.inertia == (P.n, 0)                          # a stable equilibrium
    assert P.energy(res.x) < P.energy(flat.x) - 1e-6 * abs(P.energy(flat.x))
    assert np.linalg.norm(P.residual(res.x)) < 1e-9 * P.force_scale()
    th = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    ms = []
    for r in (1.2, 1.5):
        w = P.w_at_points(res.x, np.array([r * np.cos(th), r * np.sin(th)]))
        F = np.abs(np.fft.rfft(w))
        ms.append(int(np.argmax(F[1:]) + 1))
        assert F.max() / 128 > 1e-3                        # a finite wrinkle amplitude
    print("wrinkle numbers", ms, "iterations", res.iterations)
    assert ms[0] == ms[1] and ms[0] >= 3


def test_escape_from_exact_saddle():
    """Started *at* the flat equilibrium (R = 0, K indefinite) it must leave along the
    negative-curvature mode and end at a stable state of lower energy."""
    T_out = 1e-2
    P = FvKProblem(annulus(1.0, 3.0, 0.5), Y=1.0, nu=0.3, D=1e-5,
                   bc=BoundaryConditions("load", tension=T_out, inner="load",
                                         inner_tension=2.5 * T_out))
    flat = newton(P, P.initial_state())
    res = minimize_energy(P, flat.x, max_iter=150)
    assert any(h.get("mode") == "negative-curvature" for h in res.history)
    assert res.inertia[1] == 0
    assert P.energy(res.x) < P.energy(flat.x)
    assert np.abs(P.split(res.x)[1]).max() > 1e-3


def test_stagnation_criterion_needs_no_progress_and_flat_energy():
    """A residual hovering above tol with an energy frozen to 1e-8 is accepted as the
    floating-point floor; a residual still falling, or an energy still moving, is not."""
    from fvkfem.numerics.descent import _stagnated

    tol, e = 1e-11, -7.0e-7
    flat = [{"residual": 3e-10 * (1 + 0.5 * (i % 3)), "energy": e} for i in range(60)]
    assert _stagnated(flat, e, tol, window=25)
    falling = [{"residual": 1e-6 * 0.7**i, "energy": e} for i in range(60)]
    assert not _stagnated(falling, e, tol, window=25)
    moving = [{"residual": 3e-10, "energy": e * (1 + 1e-6 * i)} for i in range(60)]
    assert not _stagnated(moving, e, tol, window=25)
    far = [{"residual": 1e-6, "energy": e} for i in range(60)]   # 1e5 x tol: not a floor
    assert not _stagnated(far, e, tol, window=25)


@pytest.mark.parametrize("lam_low, expected", [(-1e-12, 1), (-1e-2, 0)])
def test_zero_modes_tells_a_symmetry_mode_from_an_instability(lam_low, expected):
    """K v = λ M v with known spectrum {lam_low, 1, 2, ...} (M ≠ I): a negative pivot whose
    eigenvalue is ~1e-12 of the next one is a zero (symmetry) mode; −1e-2 is a true
    instability. Exercises the PARDISO shift-invert path used on large tangents."""
    import scipy.sparse as sp

    from fvkfem.numerics.eigen import zero_modes

    n = 400
    rng = np.random.default_rng(3)
    lam = np.r_[lam_low, 1.0 + np.arange(n - 1)]
    m = 1.0 + rng.random(n)                       # diagonal mass
    Q = sp.diags(np.sqrt(m))
    K = (Q @ sp.diags(lam) @ Q).tocsr()           # K = M^½ Λ M^½  ->  K v = λ M v
    M = sp.diags(m).tocsr()
    assert LinearSolver("pardiso").factorize(K).inertia[1] == 1
    assert zero_modes(K, M, 1, kscale=float(np.mean(lam))) == expected


class _SoftQuartic:
    """E = (x0^4 / 4 + lam x0^2 / 2) + (x1^2 + x2^2) / 2 + c x0^2 x1: a stiff pair slaved
    to one soft coordinate whose energy is quartic, so Newton converges only linearly
    along it (ratio ~2/3), with a positive-definite tangent and Armijo steps throughout
    (the wrinkled-path pattern of pipeline_drops.md, session 12). Counts assemblies."""

    def __init__(self, lam=1e-8, c=0.1):
        self.lam, self.c, self.assemblies = lam, c, 0

    def energy(self, x):
        return (x[0] ** 4 / 4 + self.lam * x[0] ** 2 / 2 + (x[1] ** 2 + x[2] ** 2) / 2
                + self.c * x[0] ** 2 * x[1])

    def residual(self, x):
        return np.array([x[0] ** 3 + self.lam * x[0] + 2 * self.c * x[0] * x[1],
                         x[1] + self.c * x[0] ** 2, x[2]])

    def tangent(self, x):
        self.assemblies += 1
        return sp.csr_matrix(np.array([[3 * x[0] ** 2 + self.lam + 2 * self.c * x[1],
                                        2 * self.c * x[0], 0.0],
                                       [2 * self.c * x[0], 1.0, 0.0], [0.0, 0.0, 1.0]]))

    def residual_and_tangent(self, x):
        return self.residual(x), self.tangent(x)

    def mass_matrix(self):
        return sp.identity(3, format="csr")

    def external_force(self):
        return np.zeros(3)


def test_descent_after_newton_continues_from_newtons_iterate_not_from_its_start():
    """Newton fails (max_iter 8) on the soft quartic; every step was the descent's own,
    so descend_after_newton starts from Newton's last iterate: the same end state and
    iteration count as the descent from Newton's start, 8 assemblies fewer."""
    x0 = np.array([1.0, 0.3, -0.2])
    P = _SoftQuartic()
    with pytest.raises(ConvergenceError) as info:
        newton(P, x0, max_iter=8)
    hist = info.value.details["history"]
    assert all(h["armijo"] and h["inertia"][1] == 0 for h in hist[1:])   # the premise
    assert newton_prefix(P, info.value, DESCENT_RTOL, DESCENT_ATOL) is not None
    P.assemblies = 0
    full = descend(P, x0)
    n_full = P.assemblies
    P.assemblies = 0
    short = descend_after_newton(P, x0, info.value)
    assert short.converged and full.converged
    assert short.iterations == full.iterations > 8
    assert np.allclose(short.x, full.x, rtol=0.0, atol=1e-14)
    assert [h["residual"] for h in short.history] == pytest.approx(
        [h["residual"] for h in full.history], rel=1e-12)
    assert P.assemblies == n_full - 8


def test_descent_after_newton_starts_over_where_newton_left_the_descent_path():
    """A Newton step the descent would not take (here: a record whose energy Armijo test
    did not accept it; or no iterate carried) makes descend_after_newton descend from the
    start, exactly as descend."""
    x0 = np.array([1.0, 0.3, -0.2])
    P = _SoftQuartic()
    with pytest.raises(ConvergenceError) as info:
        newton(P, x0, max_iter=8)
    info.value.details["history"][3]["armijo"] = False
    assert newton_prefix(P, info.value, DESCENT_RTOL, DESCENT_ATOL) is None
    P.assemblies = 0
    again = descend_after_newton(P, x0, info.value)
    n_again = P.assemblies
    P.assemblies = 0
    full = descend(P, x0)
    assert n_again == P.assemblies and np.array_equal(again.x, full.x)
    assert newton_prefix(P, ConvergenceError("no details"), DESCENT_RTOL, DESCENT_ATOL) is None
    # an indefinite tangent on the way: the descent would have shifted it
    with pytest.raises(ConvergenceError) as info2:
        newton(P, x0, max_iter=8)
    info2.value.details["history"][2]["inertia"] = (2, 1)
    assert newton_prefix(P, info2.value, DESCENT_RTOL, DESCENT_ATOL) is None
