"""Stress-based extent of the wrinkled zone (fvkfem.analysis.tension_field).

References are closed forms: the tension-field solution of the Lamé annulus (design.md,
``fvkfem.theory.closed_forms.lame_tension_field``) and the Lamé field itself,
σ_rr = A + B/r², σ_θθ = A − B/r² with σ_rr(R_in) = T_in, σ_rr(R_out) = T_out.
"""

import numpy as np
import pytest

from fvkfem.analysis.tension_field import hoop_crossing, lame_fit, stress_extent
from fvkfem.theory.closed_forms import lame_tension_field


def _tft_profile(tau: float, R_out: float, r: np.ndarray, residual: float = 0.0):
    """Exact TFT stresses of the annulus (T_out = 1, R_in = 1); ``residual`` adds a uniform
    hoop compression inside L, as a finite-bendability state keeps."""
    L = lame_tension_field(tau, 1.0, 1.0, R_out).L
    # outer Lamé field: σ_θθ(L) = 0, σ_rr(R_out) = 1  ->  A = B/L², A + B/R_out² = 1
    B = 1.0 / (1.0 / L**2 + 1.0 / R_out**2)
    A = B / L**2
    srr = np.where(r < L, tau / r, A + B / r**2)
    stt = np.where(r < L, -residual, A - B / r**2)
    return L, srr, stt


@pytest.mark.parametrize("tau, R_out", [(5.0, 8.0), (4.0, 6.0), (3.0, 20.0)])
def test_exact_tension_field_gives_L(tau, R_out):
    r = np.linspace(1.01, R_out, 200)
    L, srr, stt = _tft_profile(tau, R_out, r, residual=1e-3)
    ext = stress_extent(r, srr, stt, R_out)
    assert ext.lame_fit == pytest.approx(L, rel=1e-10)
    assert ext.misfit < 1e-12
    assert ext.crossing == pytest.approx(L, abs=r[1] - r[0])   # within one bin


def test_radial_force_balance_continuity():
    """The TFT profile used above is continuous in σ_rr at L (force balance r σ_rr = T_in R_in
    carried to L), so the test profile itself is the theory's, not a fit target."""
    tau, R_out = 5.0, 8.0
    L = lame_tension_field(tau, 1.0, 1.0, R_out).L
    r = np.array([L * (1 - 1e-12), L * (1 + 1e-12)])
    _, srr, _ = _tft_profile(tau, R_out, r)
    assert srr[0] == pytest.approx(srr[1], rel=1e-9)


def test_unwrinkled_lame_field_reads_its_own_zero():
    """A purely elastic (axisymmetric) Lamé state: crossing and fit agree at (B/A)^{1/2}."""
    T_in, T_out, R_out = 5.0, 1.0, 8.0
    B = (T_in - T_out) / (1.0 - 1.0 / R_out**2)
    A = T_in - B
    r = np.linspace(1.0, R_out, 400)
    ext = stress_extent(r, A + B / r**2, A - B / r**2, R_out)
    assert ext.lame_fit == pytest.approx(np.sqrt(B / A), rel=1e-10)
    assert ext.crossing == pytest.approx(np.sqrt(B / A), rel=1e-4)
    # and it is far below the tension-field extent: the criterion tells the states apart
    assert ext.lame_fit < 0.8 * lame_tension_field(T_in, T_out, 1.0, R_out).L


def test_partial_relaxation_lies_between():
    """A state whose hoop compression is only partly relaxed (blend of Lamé and TFT) reads
    an extent between the two: the reading is monotone in the relaxation."""
    tau, R_out = 5.0, 8.0
    r = np.linspace(1.01, R_out, 300)
    L, srr_t, stt_t = _tft_profile(tau, R_out, r)
    B = (tau - 1.0) / (1.0 - 1.0 / R_out**2)
    A = tau - B
    srr_l, stt_l = A + B / r**2, A - B / r**2
    reads = [stress_extent(r, (1 - c) * srr_l + c * srr_t, (1 - c) * stt_l + c * stt_t,
                           R_out).lame_fit for c in (0.0, 0.5, 0.9, 1.0)]
    assert np.all(np.diff(reads) > 0)
    assert reads[0] == pytest.approx(np.sqrt(B / A), rel=1e-10)
    assert reads[-1] == pytest.approx(L, rel=1e-10)


def test_no_wrinkled_zone_is_reported_not_guessed():
    r = np.linspace(1.0, 8.0, 100)
    ext = stress_extent(r, 1.0 + 0 * r, 0.5 + 0 * r, 8.0)
    assert ext.lame_fit is None and ext.crossing is None
    assert "nowhere compressive" in ext.note
    ext = stress_extent(r, 1.0 + 0 * r, -0.5 + 0 * r, 8.0)
    assert ext.lame_fit is None and "does not turn tensile" in ext.note


def test_crossing_interpolates_and_fit_recovers_coefficients():
    r = np.array([1.0, 2.0, 3.0])
    assert hoop_crossing(r, np.array([-1.0, -0.5, 0.5])) == pytest.approx(2.5)
    rr = np.linspace(2.0, 6.0, 30)
    A, B, misfit = lame_fit(rr, 0.7 + 3.0 / rr**2, 0.7 - 3.0 / rr**2)
    assert (A, B) == (pytest.approx(0.7), pytest.approx(3.0))
    assert misfit < 1e-12
