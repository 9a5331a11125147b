"""Tension-field (wrinkled) leading-order branch.

Independent reference: solve_bvp of the free-boundary problem for the tensile core with the
unknowns L_I, L_O and the paper's matching relations (ToCondFT) and closing relation
(FTtrans) imposed directly -- no use of k or of the eliminated equation (wrinksExact).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_bvp

from fvkfem.errors import InputError
from fvkfem.theory.leading_order import solve_membrane, universal_constants
from fvkfem.theory.tension_field import (log_tau_bar_from_T_O, solve_L_I, solve_tension_field,
                                         tau_bar_from_L_I)


def bvp_tension_field(tau: float, n: int = 200):
    """Core 0 < r < L_I in s = r/L_I; y1 = sigma_rr, y2 = sigma_rr + sigma_tt; p = (L_I, L_O).

    BCs: regular centre; sigma_tt(L_I) = 0; psi(L_I) = T_O = 2 tau L_O;
    tau^3 L_O^3 ln(L_O/L_I) = (1 - L_I^5)/80.
    """
    S = np.array([[-2.0, 1.0], [0.0, 0.0]])
    s = np.linspace(0, 1, n)
    LI0 = 0.8
    T0 = 0.45 * LI0 ** (5 / 3)
    LO0 = T0 / (2 * tau)

    def f(x, y, p):  # p = (ln L_I, ln L_O)
        return np.vstack([np.zeros_like(x), -0.5 * np.exp(2 * p[0]) * x / y[0] ** 2])

    def bc(ya, yb, p):
        LI, LO = np.exp(p)
        return np.array([ya[1] - 2 * ya[0], yb[1] - yb[0], LI * yb[0] - 2 * tau * LO,
                         80 * tau**3 * LO**3 * (p[1] - p[0]) - (1 - LI**5)])

    y0 = np.vstack([np.full(n, T0 / LI0), np.full(n, 2 * T0 / LI0)])
    sol = solve_bvp(f, bc, s, y0, p=np.log([LI0, LO0]), S=S, tol=1e-10, max_nodes=100000)
    assert sol.status == 0, sol.message
    sol.p = np.exp(sol.p)
    return sol


@pytest.mark.parametrize("tau", [0.0137, 0.1, 0.2])
def test_against_independent_free_boundary_bvp(tau):
    ref = bvp_tension_field(tau)
    t = solve_tension_field(tau)
    LI, LO = ref.p
    assert t.L_I == pytest.approx(LI, rel=1e-7)
    assert t.L_O == pytest.approx(LO, rel=1e-7)
    assert t.T_I_bar == pytest.approx(LI * ref.y[0, -1], rel=1e-7)
    r = np.linspace(0, LI, 9)
    np.testing.assert_allclose(t.sigma_rr(r), ref.sol(r / LI)[0], rtol=1e-7)


def test_matching_and_closing_relations():
    k = universal_constants().k
    for tau in (1e-5, 0.0137, 0.1, 0.22):
        t = solve_tension_field(tau)
        assert t.T_O_bar == pytest.approx(2 * tau * t.L_O, rel=1e-13)  # ToCondFT
        assert tau**3 * t.L_O**3 / t.L_I**5 == pytest.approx(k, rel=1e-12)  # FTking
        lhs = tau**3 * t.L_O**3 * math.log(t.L_O / t.L_I)
        assert lhs == pytest.approx((1 - t.L_I**5) / 80, rel=1e-10)  # FTtrans
        assert (80 * k / 3) * math.log(k * t.L_I**2 / tau**3) == pytest.approx(t.L_I**-5 - 1, rel=1e-10)
        assert tau_bar_from_L_I(t.L_I) == pytest.approx(tau, rel=1e-12)
        assert 0 < t.L_I < 1 < t.L_O


def test_radial_displacement_continuity_by_quadrature():
    # u_r(L_O) - u_r(L_I) = int (sigma_rr/Y - zeta'^2/2) dr = 0 with the computed profiles
    # (bar units: int sigma_rr dr = int zeta'^2/2 dr after the common scale factor).
    t = solve_tension_field(0.05)
    a = quad(lambda r: float(t.sigma_rr(r)), t.L_I, t.L_O, points=[1.0], epsabs=0, epsrel=1e-12)[0]
    b = quad(lambda r: 0.5 * float(t.slope(r)) ** 2, t.L_I, t.L_O, points=[1.0], epsabs=0,
             epsrel=1e-12)[0]
    assert a == pytest.approx(b, rel=1e-9)


def test_continuity_with_membrane_at_onset():
    c = universal_constants()
    t = solve_tension_field(c.tau_c)
    assert t.L_I == pytest.approx(1.0, abs=1e-14) and t.L_O == pytest.approx(1.0, rel=1e-12)
    m = solve_membrane(c.tau_c)
    assert t.T_I_bar == pytest.approx(m.T_I_bar, rel=1e-10)
    assert t.center_deflection == pytest.approx(m.center_deflection, rel=1e-9)
    r = np.linspace(0.05, 3, 30)
    np.testing.assert_allclose(t.sigma_rr(r), m.sigma_rr(r), rtol=1e-8)
    np.testing.assert_allclose(t.zeta(r), m.zeta(r), rtol=1e-8, atol=1e-12)
    # just below onset L_I < 1 < L_O and both approach 1
    e = 1e-4
    s = solve_tension_field(c.tau_c * (1 - e))
    assert s.L_I < 1 < s.L_O and abs(s.L_I - 1) < 1e-2 and abs(s.L_O - 1) < 1e-2


def test_profiles_four_regions():
    t = solve_tension_field(0.02)
    e = 1e-9
    # stresses continuous at L_I and L_O; hoop zero in the wrinkled zone
    for x in (t.L_I, t.L_O):
        for f in (t.psi, t.sigma_rr, t.sigma_tt):
            assert float(f(x * (1 - e))) == pytest.approx(float(f(x * (1 + e))), rel=1e-6, abs=1e-7)
    rw = np.linspace(t.L_I * 1.001, t.L_O * 0.999, 50)
    assert np.all(t.sigma_tt(rw) == 0.0)
    np.testing.assert_allclose(t.sigma_rr(rw), t.T_O_bar / rw, rtol=1e-14)
    assert np.all(t.sigma_tt(np.linspace(0, t.L_I * 0.999, 50)) > 0)
    far = np.array([10 * t.L_O, 1e4 * t.L_O])
    np.testing.assert_allclose(t.sigma_rr(far), t.tau_bar, rtol=1e-2)
    np.testing.assert_allclose(t.region(np.array([0.1, (t.L_I + 1) / 2, 1.5, 2 * t.L_O])), [0, 1, 2, 3])
    # shape: continuous at L_I, zeta(1) = 0, zero outside, psi zeta' = r^2 in core and wet zone
    assert float(t.zeta(t.L_I * (1 - e))) == pytest.approx(float(t.zeta(t.L_I * (1 + e))), rel=1e-7)
    assert float(t.zeta(1.0)) == pytest.approx(0.0, abs=1e-14)
    assert np.all(t.zeta(np.array([1.2, 5.0])) == 0)
    h = 1e-6
    r = np.array([0.2 * t.L_I, 0.7 * t.L_I, (t.L_I + 1) / 2])
    dz = (t.zeta(r + h) - t.zeta(r - h)) / (2 * h)
    np.testing.assert_allclose(t.psi(r) * dz, r**2, rtol=1e-6)
    # radial displacement: continuous at L_I, 1 and L_O (continuity at L_O is the closing
    # relation), Hooke in the tensile zones
    for x in (t.L_I, 1.0, t.L_O):
        lo_, hi_ = t.radial_displacement(np.array([x * (1 - e), x * (1 + e)]), 0.3)
        assert lo_ == pytest.approx(hi_, rel=1e-6)
    # paper's closed form in the wet wrinkled zone: zeta = (r^3 - 1)/(6 tau L_O) (bar units)
    rr = np.linspace(t.L_I, 1, 5)
    np.testing.assert_allclose(t.zeta(rr), (rr**3 - 1) / (6 * t.tau_bar * t.L_O), rtol=1e-12)


def test_exact_log_identity_and_small_tau_law():
    c = universal_constants()
    taus = np.array([1e-3, 1e-6, 1e-12, 1e-30, 1e-100])
    sols = [solve_tension_field(t) for t in taus]
    for t, s in zip(taus, sols):
        # exact: T^-3 = C - 10 ln tau + (20/3) ln L_I
        assert s.T_I_bar**-3 == pytest.approx(c.C - 10 * math.log(t) + 20 / 3 * math.log(s.L_I), rel=1e-11)
    # the paper's law T^-3 ~ C - 10 ln tau holds in ratio; the gap (20/3)|ln L_I| grows like
    # (4/3) ln(80 k (ln k/3 - ln tau)) (paper's L_I estimate), i.e. only ln ln
    ratio = np.array([s.T_I_bar**-3 / (c.C - 10 * math.log(t)) for t, s in zip(taus, sols)])
    assert np.all(np.diff(ratio) > 0) and 0.98 < ratio[-1] < 1
    gap = np.array([c.C - 10 * math.log(t) - s.T_I_bar**-3 for t, s in zip(taus, sols)])
    est = 4 / 3 * np.log(80 * c.k * (math.log(c.k) / 3 - np.log(taus)))
    rel = np.abs(gap / est - 1)
    assert np.all(np.diff(rel) < 0) and rel[-1] < 0.01
    # the paper's asymptotic L_I
    LI_est = (80 * c.k * (math.log(c.k) / 3 - np.log(taus))) ** -0.2
    e = np.abs(np.array([s.L_I for s in sols]) / LI_est - 1)
    assert np.all(np.diff(e) < 0) and e[-1] < 1e-2


def test_inverse_explicit_and_log_input():
    for tau in (1e-40, 1e-3, 0.15):
        s = solve_tension_field(tau)
        lt, _ = log_tau_bar_from_T_O(s.T_O_bar)
        assert lt == pytest.approx(math.log(tau), rel=1e-11)
    # tensions below the float range are reachable through ln tau
    LI = solve_L_I(log_tau_bar=-5000.0)
    assert tau_bar_from_L_I(LI) == 0.0 and 0 < LI < 0.3


def test_tension_field_rejects_unwrinkled_tau():
    with pytest.raises(InputError):
        solve_tension_field(1.01 * universal_constants().tau_c)
    with pytest.raises(InputError):
        solve_tension_field(-0.1)
