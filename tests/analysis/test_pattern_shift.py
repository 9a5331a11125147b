"""States with N + s wrinkles made from one with N (fvkfem.analysis.pattern_shift).

Reference: the analytic pattern A(r) cos(N θ + φ) on top of an axisymmetric part and a
first harmonic (what an off-centre drop carries): the shift must give
A(r) N/(N+s) cos((N+s) θ + φ) and leave the rest alone.
"""

from types import SimpleNamespace as NS

import numpy as np
import pytest
from skfem import MeshTri

import fvkfem.analysis.pattern_shift as ps
from fvkfem.analysis.measure import wrinkle_measure
from fvkfem.analysis.pattern_shift import shift_harmonics, shifted_state, taper, wrinkle_band
from fvkfem.errors import ConvergenceError, InputError
from fvkfem.fem import BoundaryConditions, FvKProblem

N_TH = 256


def _pattern(N, gain=1.0):
    r = np.linspace(1.2, 2.2, 9)[:, None]
    th = 2 * np.pi * np.arange(N_TH)[None, :] / N_TH
    A = np.sin(np.pi * (r - 1.2)) ** 2
    base = 0.3 * r**2 + 0.05 * r * np.cos(th) + 0.02 * np.cos(2 * th)
    return base, gain * A * np.cos(N * th + 0.4)


@pytest.mark.parametrize("shift", [1, 2, -1, -3])
def test_shift_moves_the_wrinkle_harmonic_with_its_excess_length(shift):
    base, wr = _pattern(9)
    _, want = _pattern(9 + shift, gain=9 / (9 + shift))
    dW = shift_harmonics(base + wr, shift, k_min=4)
    np.testing.assert_allclose(base + wr + dW, base + want, atol=1e-12)


def test_zero_shift_is_no_change_and_bad_k_min_is_refused():
    base, wr = _pattern(7)
    assert np.max(np.abs(shift_harmonics(base + wr, 0, k_min=3))) < 1e-13
    with pytest.raises(ValueError, match="raise k_min"):
        shift_harmonics(base + wr, -3, k_min=3)
    with pytest.raises(ValueError, match="outside"):
        shift_harmonics(base + wr, 1, k_min=0)


def test_taper_is_one_inside_and_zero_at_the_ends():
    r = np.linspace(1.0, 2.0, 101)
    t = taper(r, 1.0, 2.0, frac=0.1)
    assert t[0] == 0.0 and t[-1] == 0.0
    assert np.all(t[(r >= 1.1) & (r <= 1.9)] == 1.0)
    assert np.all(np.diff(t[r <= 1.1]) >= 0)


@pytest.fixture(scope="module")
def problem():
    m = MeshTri.init_circle(5).scaled(3.0)          # ~4 k triangles, h ~ 0.08 on r < 3
    return FvKProblem(m, Y=1.0, nu=0.3, D=1e-5,
                      loads=[],
                      bc=BoundaryConditions("load", tension=1e-2))


@pytest.mark.parametrize("shift", [1, -2])
def test_shifted_state_on_a_morley_plate_about_an_offset_centre(problem, shift):
    """w = A(ρ) cos(6 φ) about c = (0.3, 0) on the Morley space; after the shift the
    measured wrinkle number is 6 + s and the amplitude 6/(6+s) of the original, u kept."""
    P, c, N = problem, (0.3, 0.0), 6

    def w(X):
        rho, phi = np.hypot(X[0] - c[0], X[1] - c[1]), np.arctan2(X[1], X[0] - c[0])
        return 1e-3 * np.sin(np.pi * np.clip(rho - 1.1, 0, 1.2) / 1.2) ** 2 * np.cos(N * phi)

    y = P.expand(P.initial_state())
    y[P.Nu:P.Nu + P.Nw] = P.basis_w.project(w)
    x = P.restrict(y)
    radii = np.linspace(1.2, 2.2, 12)
    measure = wrinkle_measure(P, c, radii)
    n0, a0 = measure(x)
    assert n0 == N
    xs = shifted_state(P, x, c, 1.05, 2.35, shift, k_min=3)
    n1, a1 = measure(xs)
    assert n1 == N + shift
    assert a1 == pytest.approx(a0 * N / (N + shift), rel=0.03)
    np.testing.assert_array_equal(P.split(xs)[0], P.split(x)[0])
    assert np.array_equal(shifted_state(P, x, c, 1.05, 2.35, 0, k_min=3), x)


def _six_wrinkles(P, c=(0.3, 0.0)):
    def w(X):
        rho, phi = np.hypot(X[0] - c[0], X[1] - c[1]), np.arctan2(X[1], X[0] - c[0])
        return 1e-3 * np.sin(np.pi * np.clip(rho - 1.1, 0, 1.2) / 1.2) ** 2 * np.cos(6 * phi)
    y = P.expand(P.initial_state())
    y[P.Nu:P.Nu + P.Nw] = P.basis_w.project(w)
    return P.restrict(y)


def test_a_failed_seed_is_a_row_with_its_reason_and_iterations(problem, monkeypatch):
    """A descent that fails (its ConvergenceError carries iterations and the last
    iterate) and a shift the spectrum cannot take both give rows; the band goes on."""
    def failing(P, x0, ctx=None, **kw):
        raise ConvergenceError("forced by the test", iterations=7, residual=1.0, x=x0)
    monkeypatch.setattr(ps, "descend", failing)
    P, c = problem, (0.3, 0.0)
    rows = ps.wrinkle_band(P, _six_wrinkles(P, c), None, c, np.linspace(1.2, 2.2, 12),
                           [1, -5], k_min=3, log=lambda m: None)
    assert [r["shift"] for r in rows] == [1, -5]
    one, bad = rows
    assert not one["converged"] and one["iterations"] == 7 and "forced" in one["reason"]
    assert one["N"] == 7 and one["energy"] is not None     # the last iterate: the seed
    assert not bad["converged"] and "raise k_min" in bad["reason"] and "N" not in bad


def test_a_sector_or_a_mixed_element_is_refused():
    with pytest.raises(InputError, match="full sheet"):
        wrinkle_band(NS(periodic=NS(angle=0.5)), None, None, (0, 0), [1.0, 2.0], [1])
    with pytest.raises(InputError, match="HHJ"):
        wrinkle_band(NS(saddle_point=True), None, None, (0, 0), [1.0, 2.0], [1])


def test_nyquist_bin_is_neither_source_nor_target():
    n = 16
    th = 2 * np.pi * np.arange(n) / n
    W = np.cos(7 * th + 0.3)[None, :]          # k = 7 -> 8 would land on Nyquist (n = 16)
    dW = shift_harmonics(W, 1, k_min=3)
    np.testing.assert_allclose(W + dW, 0.0, atol=1e-12)    # removed, not half-moved
    W = np.cos(6 * th + 0.3)[None, :]
    np.testing.assert_allclose(W + shift_harmonics(W, 1, k_min=3),
                               6 / 7 * np.cos(7 * th + 0.3)[None, :], atol=1e-12)
