"""Classical closed forms: plates, pre-tensioned plates, buckling, Lame annulus and its TFT."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_bvp
from scipy.special import j0, j1

from fvkfem.errors import InputError, ModelValidityError
from fvkfem.theory.closed_forms import (buckling_coefficient, buckling_load, flexural_rigidity,
                                        lame_annulus, lame_onset_ratio, lame_tension_field,
                                        plate_center_deflection, plate_deflection,
                                        tensioned_plate_deflection)


def bvp_plate(q, a, D, T, nu, edge, n=200):
    """Independent: D lap^2 w - T lap w = q as a first-order system y = (w, w', m, m'), m = lap w.

    w'' = m - w'/r, m'' = (T m + q)/D - m'/r (singular terms at r = 0).
    """
    S = np.diag([0.0, -1.0, 0.0, -1.0])
    r = np.linspace(0, a, n)

    def f(x, y):
        return np.vstack([y[1], y[2], y[3], (T * y[2] + q) / D])

    def bc(ya, yb):
        edge_bc = yb[1] if edge == "clamped" else (yb[2] - yb[1] / a) + nu * yb[1] / a
        return np.array([ya[1], ya[3], yb[0], edge_bc])

    sol = solve_bvp(f, bc, r, np.zeros((4, n)), S=S, tol=1e-10, max_nodes=100000)
    assert sol.status == 0, sol.message
    return sol


def test_plate_formulas():
    q, a, D, nu = 2.0, 0.5, 3.0, 0.3
    assert plate_center_deflection(q, a, D, nu, "clamped") == pytest.approx(q * a**4 / (64 * D))
    assert plate_center_deflection(q, a, D, nu, "simply_supported") == pytest.approx(
        (5 + nu) * q * a**4 / (64 * (1 + nu) * D))
    r = np.linspace(0, a, 11)
    for edge in ("clamped", "simply_supported"):
        ref = bvp_plate(q, a, D, 0.0, nu, edge)
        np.testing.assert_allclose(plate_deflection(r, q, a, D, nu, edge), ref.sol(r)[0],
                                   rtol=1e-7, atol=1e-12)
    assert flexural_rigidity(2e11, 1e-3, 0.3) == pytest.approx(2e11 * 1e-9 / (12 * 0.91))


@pytest.mark.parametrize("edge", ["clamped", "simply_supported"])
@pytest.mark.parametrize("T", [0.3, 3.99, 4.01, 50.0])
def test_tensioned_plate_against_bvp(edge, T):
    q, a, D, nu = 1.0, 1.0, 1.0, 0.3  # kappa a = sqrt(T): both series and Bessel branches
    r = np.linspace(0, a, 11)
    ref = bvp_plate(q, a, D, T, nu, edge)
    np.testing.assert_allclose(tensioned_plate_deflection(r, q, a, D, T, nu, edge),
                               ref.sol(r)[0], rtol=1e-6, atol=1e-10)


@pytest.mark.parametrize("edge", ["clamped", "simply_supported"])
def test_tensioned_plate_limits(edge):
    q, a, nu = 1.0, 1.0, 0.3
    r = np.linspace(0, 0.9, 7)
    # membrane limit D -> 0: relative error ~ (kappa a)^-1 (boundary layer of width 1/kappa)
    D = np.array([1e-4, 1e-6, 1e-8])
    T = 1.0
    mem = q * (a**2 - r**2) / (4 * T)
    err = np.array([np.max(np.abs(tensioned_plate_deflection(r, q, a, d, T, nu, edge) / mem - 1)) for d in D])
    kappa_a = np.sqrt(T / D) * a
    rate = np.polyfit(np.log(kappa_a), np.log(err), 1)[0]
    assert rate == pytest.approx(-1.0 if edge == "clamped" else -2.0, abs=0.05)
    # plate limit T -> 0: relative error ~ (kappa a)^2
    Ts = np.array([1e-2, 1e-4, 1e-6])
    plate = plate_deflection(r, q, a, 1.0, nu, edge)
    err = np.array([np.max(np.abs(tensioned_plate_deflection(r, q, a, 1.0, t, nu, edge) / plate - 1)) for t in Ts])
    rate = np.polyfit(np.log(np.sqrt(Ts)), np.log(err), 1)[0]
    assert rate == pytest.approx(2.0, abs=0.02)
    # continuity of the series / Bessel switch at kappa a = 2
    lo = tensioned_plate_deflection(r, q, a, 1.0, 4 * (1 - 1e-12), nu, edge)
    hi = tensioned_plate_deflection(r, q, a, 1.0, 4 * (1 + 1e-12), nu, edge)
    np.testing.assert_allclose(lo, hi, rtol=1e-11)


def test_buckling_coefficients():
    c = buckling_coefficient("clamped")
    assert c == pytest.approx(14.68, abs=0.005)  # design.md / Timoshenko
    assert j1(math.sqrt(c)) == pytest.approx(0.0, abs=1e-14)
    s = buckling_coefficient("simply_supported", 0.3)
    assert s == pytest.approx(4.198, abs=5e-4)  # design.md
    z = math.sqrt(s)
    assert z * j0(z) - 0.7 * j1(z) == pytest.approx(0.0, abs=1e-13)
    # it is the lowest root: no sign change of the characteristic function below it
    zz = np.linspace(1e-3, z * 0.999, 500)
    assert np.all(zz * j0(zz) - 0.7 * j1(zz) > 0)
    assert buckling_load(2.0, 0.5, "clamped") == pytest.approx(c * 2.0 / 0.25)
    # ss coefficient increases with nu (stiffer edge moment)
    assert buckling_coefficient("ss", 0.0) < s < buckling_coefficient("ss", 0.5)


def test_lame_annulus():
    L = lame_annulus(3.0, 1.0, 1.0, 4.0)
    assert float(L.sigma_rr(1.0)) == pytest.approx(3.0)
    assert float(L.sigma_rr(4.0)) == pytest.approx(1.0)
    r = np.linspace(1, 4, 30)
    h = 1e-6
    # equilibrium d(r sigma_rr)/dr = sigma_tt
    d = ((r + h) * L.sigma_rr(r + h) - (r - h) * L.sigma_rr(r - h)) / (2 * h)
    np.testing.assert_allclose(d, L.sigma_tt(r), rtol=1e-7)
    # onset of hoop compression at tau_c = 2 R_out^2/(R_in^2 + R_out^2)
    tc = lame_onset_ratio(1.0, 4.0)
    assert tc == pytest.approx(32 / 17)
    assert float(lame_annulus(tc, 1.0, 1.0, 4.0).sigma_tt(1.0)) == pytest.approx(0.0, abs=1e-13)
    assert lame_annulus(tc * 1.01, 1.0, 1.0, 4.0).compressed
    assert not lame_annulus(tc * 0.99, 1.0, 1.0, 4.0).compressed
    inf = lame_annulus(3.0, 1.0, 1.0, None)
    assert float(inf.sigma_rr(1e6)) == pytest.approx(1.0)


def test_lame_tension_field():
    Ri, Ro, Tout = 1.0, 10.0, 1.0
    for tau in (2.5, 4.0, 9.0):
        s = lame_tension_field(tau * Tout, Tout, Ri, Ro)
        assert s.wrinkled
        # L solves T_in R_in (R_out^2 + L^2) = 2 T_out L R_out^2, and is the smaller root
        assert tau * Ri * (Ro**2 + s.L**2) == pytest.approx(2 * Tout * s.L * Ro**2, rel=1e-12)
        other = Ro**2 / s.L  # product of the roots is R_out^2
        assert Ri < s.L < Ro < other
        r = np.array([s.L * (1 - 1e-10), s.L * (1 + 1e-10)])
        np.testing.assert_allclose(*s.sigma_rr(r).reshape(2, 1), rtol=1e-8)
        np.testing.assert_allclose(s.sigma_tt(r), 0.0, atol=1e-8)
        assert float(s.sigma_rr(Ro)) == pytest.approx(Tout, rel=1e-12)
        assert float(s.sigma_rr(Ri)) == pytest.approx(tau * Tout, rel=1e-12)
        assert np.all(s.sigma_tt(np.linspace(s.L, Ro, 20)) >= 0)
    # onset: L -> R_in at tau_c
    tc = lame_onset_ratio(Ri, Ro)
    assert lame_tension_field(tc * (1 + 1e-9), Tout, Ri, Ro).L == pytest.approx(Ri, rel=1e-6)
    assert not lame_tension_field(tc * 0.999, Tout, Ri, Ro).wrinkled
    # infinite sheet L = tau R_in/2, approached as R_out^-2
    tau = 4.0
    assert lame_tension_field(tau, 1.0, Ri, None).L == pytest.approx(tau * Ri / 2)
    Ros = np.array([100.0, 1000.0, 10000.0])
    d = np.array([lame_tension_field(tau, 1.0, Ri, R).L - tau * Ri / 2 for R in Ros])
    assert np.polyfit(np.log(Ros), np.log(d), 1)[0] == pytest.approx(-2.0, abs=0.01)
    assert d[-1] * Ros[-1] ** 2 == pytest.approx(tau**3 * Ri**3 / 8, rel=1e-3)  # expansion
    with pytest.raises(ModelValidityError):
        lame_tension_field(12.0, 1.0, 1.0, 10.0)  # wrinkles would reach R_out


def test_bad_input():
    with pytest.raises(InputError):
        plate_deflection(0.0, 1.0, 1.0, 1.0, edge="glued")
    with pytest.raises(InputError):
        lame_annulus(1.0, 1.0, 2.0, 1.0)
    with pytest.raises(InputError):
        lame_tension_field(-1.0, 1.0, 1.0, 2.0)
