"""Wrinkle analysis on synthetic fields with a known pattern (the truth is built in)."""

import numpy as np
import pytest

from fvkfem.analysis.wrinkles import (analyse_wrinkles, azimuthal_spectrum,
                                      one_sided_limit, polar_stress_average)


def _synthetic(N, r1, r2, amp, c=(0.3, -0.2), phase=0.7, noise_modes=()):
    """w = A(r) cos(N θ + phase) with a smooth bump A(r) on (r1, r2) plus an axisymmetric part."""
    def A(r):
        x = np.clip((r - r1) / (r2 - r1), 0, 1)
        return amp * np.sin(np.pi * x) ** 2

    def w(p):
        x, y = p[0] - c[0], p[1] - c[1]
        r, th = np.hypot(x, y), np.arctan2(y, x)
        out = -0.5 * (1 - r**2) + A(r) * np.cos(N * th + phase)
        for m, a in noise_modes:
            out += a * A(r) * np.sin(m * th)
        return out
    return w, A, c


@pytest.mark.parametrize("N", [7, 23, 61])
def test_number_amplitude_extent_recovered(N):
    w, A, c = _synthetic(N, 0.6, 1.8, 1e-3, noise_modes=[(N + 3, 0.3), (5, 0.2)])
    radii = np.linspace(0.1, 2.5, 241)
    spec = azimuthal_spectrum(w, c, radii, n_theta=512)
    res = analyse_wrinkles(spec)
    assert res.number == N
    assert res.amplitude == pytest.approx(1e-3, rel=1e-6)
    # A(r) >= 0.1 max  <=>  sin^2(pi x) >= 0.1
    x = np.arcsin(np.sqrt(0.1)) / np.pi
    assert res.L_I == pytest.approx(0.6 + 1.2 * x, abs=0.01)
    assert res.L_O == pytest.approx(1.8 - 1.2 * x, abs=0.01)
    np.testing.assert_allclose(res.amplitude_profile, A(radii), atol=1e-12)


def test_no_wrinkles_returns_none():
    spec = azimuthal_spectrum(lambda p: -(p[0] ** 2 + p[1] ** 2), (0, 0), np.linspace(0.1, 1, 10))
    assert analyse_wrinkles(spec, min_amplitude=1e-12) is None


def test_excluded_band_changes_choice():
    # mode 9 lives only near r = 1 (a "kink" band), mode 30 elsewhere with less power
    def w(p):
        r, th = np.hypot(*p), np.arctan2(p[1], p[0])
        return (np.exp(-((r - 1) / 0.02) ** 2) * np.cos(9 * th)
                + 0.2 * np.exp(-((r - 1.5) / 0.3) ** 2) * np.cos(30 * th))
    spec = azimuthal_spectrum(w, (0, 0), np.linspace(0.5, 2.5, 401))
    assert analyse_wrinkles(spec).number == 9
    assert analyse_wrinkles(spec, exclude=[(0.9, 1.1)]).number == 30


def test_polar_stress_of_lame_field():
    # Lamé: sigma_rr = A + B/r^2, sigma_tt = A - B/r^2 written in Cartesian components
    A, B = 2.0, 0.5

    def stress(p):
        x, y = p
        r2 = x * x + y * y
        c2, s2, cs = x * x / r2, y * y / r2, x * y / r2
        srr, stt = A + B / r2, A - B / r2
        return np.vstack([srr * c2 + stt * s2, (srr - stt) * cs, srr * s2 + stt * c2])

    radii = np.linspace(0.5, 3, 11)
    srr, stt = polar_stress_average(stress, (0, 0), radii)
    np.testing.assert_allclose(srr, A + B / radii**2, rtol=1e-12)
    np.testing.assert_allclose(stt, A - B / radii**2, rtol=1e-12, atol=1e-13)


def test_one_sided_limits_of_a_jump():
    r = np.array([0.9, 0.95, 1.05, 1.1])
    f = np.where(r < 1, 2 * r, 5 + r)
    assert one_sided_limit(r, f, 1.0, "inside") == pytest.approx(2.0)
    assert one_sided_limit(r, f, 1.0, "outside") == pytest.approx(6.0)
