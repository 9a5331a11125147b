"""Per-direction wrinkled zones and their extents (fvkfem.analysis.zones) on synthetic
fields whose answers are closed forms: a Lamé stress field (sigma_tt = A - B/r^2, exact
hoop stress and its zero r = (B/A)^(1/2)), a hoop stress with prescribed zeros, and a
wrinkle pattern f(r) cos(m theta) with a known support."""

import math

import numpy as np
import pytest

from fvkfem.analysis.zones import (DiscObstacle, PolarZone, amplitude_extent_windows, hoop_in_zone,
                                   hoop_stress, outer_field_extent_windows,
                                   stress_extent_windows, window_centres, window_room)


def _lame_q(center, A, B, n=40000, r_max=3.0, seed=0):
    """Quadrature-like dict of a Lamé field about ``center``: sigma_rr = A + B/r^2,
    sigma_tt = A - B/r^2, Cartesian components, equal-area points in the disc."""
    rng = np.random.default_rng(seed)
    r = r_max * np.sqrt(rng.uniform(0.01, 1.0, n))
    th = rng.uniform(-math.pi, math.pi, n)
    x, y = center[0] + r * np.cos(th), center[1] + r * np.sin(th)
    srr, stt = A + B / r**2, A - B / r**2
    c, s = np.cos(th), np.sin(th)
    N = np.empty((2, 2, n))
    N[0, 0] = srr * c * c + stt * s * s
    N[1, 1] = srr * s * s + stt * c * c
    N[0, 1] = N[1, 0] = (srr - stt) * c * s
    # shape (2, elements, points) / (elements, points): one point per "element"
    return {"x": np.stack([x, y])[:, :, None], "N": N[:, :, :, None],
            "dx": np.full((n, 1), math.pi * r_max**2 / n)}, r, th


def test_hoop_stress_of_a_lame_field_is_its_closed_form():
    c = (0.7, -0.4)
    q, r, _ = _lame_q(c, A=0.3, B=0.5)
    assert np.allclose(hoop_stress(q, c)[:, 0], 0.3 - 0.5 / r**2, atol=1e-12)


def test_stress_extent_windows_find_the_lame_zero_in_every_window():
    """sigma_tt = A - B/r^2 < 0 for r < (B/A)^(1/2) = 1.291: every window's compressive
    interval around R = 0.6 ends there (bin-averaged, linear crossing: within a bin)."""
    c, A, B = (0.2, 0.1), 0.3, 0.5
    q, _, _ = _lame_q(c, A, B, n=80000)
    edges = np.linspace(0.35, 2.8, 50)
    lo, hi = stress_extent_windows(q, c, 0.6, edges)
    assert lo.shape == hi.shape == (18,)
    assert np.allclose(hi, math.sqrt(B / A), atol=0.5 * (edges[1] - edges[0]))
    assert np.allclose(lo, edges[0], atol=edges[1] - edges[0])   # compressive to the grid end


def test_window_room_is_the_distance_to_the_edge_or_an_obstacle():
    """From c = (0.5, 0) in the disc |x| < 3: the room along a ray at angle t is
    -c.e + sqrt((c.e)^2 - |c|^2 + 9); a window's room is the least of its two edge rays
    and its centre ray. A disc obstacle of radius 0.5 at (2, 0) cuts the window [0, 20]
    deg at 1.0 (the ray at 0 deg), to within the sampling step."""
    c = (0.5, 0.0)

    def ray(t):
        p = c[0] * math.cos(t)
        return -p + math.sqrt(p * p - c[0] ** 2 + 9.0)
    room = window_room(c, 3.0, n=18)
    for j in range(18):
        expect = min(ray(2 * math.pi * f / 18) for f in (j, j + 0.5, j + 1))
        assert room[j] == pytest.approx(expect, rel=1e-12)
    cut = window_room(c, 3.0, [DiscObstacle((2.0, 0.0), 0.5)], n=18, step=1e-3)
    assert cut[0] == pytest.approx(1.0, abs=2e-3) and cut[17] == pytest.approx(1.0, abs=2e-3)
    assert np.allclose(cut[2:16], room[2:16])
    # an annulus' hole of radius 0.2 at the origin: from c = (0.5, 0) the window facing it
    # ([180, 200] deg; its edge ray at 180 deg meets the hole at 0.3) stops there
    hole = window_room(c, 3.0, [DiscObstacle((0.0, 0.0), 0.2)], n=18, step=1e-3)
    assert hole[9] == pytest.approx(0.3, abs=2e-3) and hole[8] == pytest.approx(0.3, abs=2e-3)
    assert hole[0] == pytest.approx(room[0])


@pytest.mark.parametrize("residual", [0.0, 0.02])
def test_outer_field_reading_finds_the_lame_zero_through_a_boundary_layer(residual):
    """A zone r < L = (B/A)^(1/2) with the Lamé field beyond; with ``residual`` a
    compression -residual x A x exp(-(r - L)/0.05) is added (the smoothed edge of a
    finite-bendability state), which moves the hoop-stress crossing outward but not the
    outer field. The reading fits r in [(L_ref + rho)/2, 0.98 rho] only, so it gives L
    in every window (to the bins' averaging, 1e-3) whatever the layer, and a misfit at
    the level of the layer's tail there."""
    c, A, B = (0.0, 0.0), 0.3, 0.5
    L = math.sqrt(B / A)
    q, r, _ = _lame_q(c, A, B, n=120000, r_max=4.0, seed=3)
    stt = np.where(r < L, 0.0, A - B / r**2) - residual * A * np.exp(-np.maximum(r - L, 0) / 0.05)
    dsig = stt - (A - B / r**2)          # change sigma_tt only: add it along e_theta e_theta
    th = np.arctan2(q["x"][1, :, 0], q["x"][0, :, 0])
    cth, sth = np.cos(th), np.sin(th)
    q["N"][0, 0, :, 0] += dsig * sth * sth
    q["N"][1, 1, :, 0] += dsig * cth * cth
    q["N"][0, 1, :, 0] -= dsig * cth * sth
    q["N"][1, 0, :, 0] -= dsig * cth * sth
    room = window_room(c, 4.0)
    edges = np.arange(0.3, 4.0, 0.025)
    L_ref = np.full(18, 1.05 * L)         # the band's start only: a reference near L
    got, misfit = outer_field_extent_windows(q, c, edges, L_ref, room)
    assert np.allclose(got, L, rtol=1e-3)
    assert np.all(misfit < 1e-3)
    _, crossing = stress_extent_windows(q, c, 0.6, np.arange(0.3, 3.9, 0.025))
    if residual:
        # the crossing is moved outward by the layer, by more than the reading's 1e-3
        assert np.all(crossing > 1.004 * L)


def test_outer_field_reading_is_nan_without_a_taut_band():
    """No room beyond the reference edge (rho <= L_ref) or too few bins: NaN."""
    q, _, _ = _lame_q((0.0, 0.0), 0.3, 0.5, n=20000)
    edges = np.linspace(0.3, 3.0, 40)
    got, _ = outer_field_extent_windows(q, (0.0, 0.0), edges, np.full(18, 2.0),
                                        np.r_[np.full(9, 1.9), np.full(9, 2.1)])
    assert np.all(np.isnan(got))


def test_stress_extent_windows_follow_a_direction_dependent_zone():
    """sigma_tt = (r - 1)(r - b(theta)), b = 2 + 0.5 cos theta: compressive on
    1 < r < b(theta); window j reads its mean of b to within a bin (+ the variation of b
    over the 20-deg window)."""
    rng = np.random.default_rng(1)
    n = 120000
    r = 3.0 * np.sqrt(rng.uniform(0.01, 1.0, n))
    th = rng.uniform(-math.pi, math.pi, n)
    b = 2.0 + 0.5 * np.cos(th)
    stt = (r - 1.0) * (r - b)
    c, s = np.cos(th), np.sin(th)
    N = np.empty((2, 2, n))
    N[0, 0], N[1, 1], N[0, 1] = stt * s * s, stt * c * c, -stt * c * s
    N[1, 0] = N[0, 1]
    q = {"x": np.stack([r * c, r * s])[:, :, None], "N": N[:, :, :, None],
         "dx": np.ones((n, 1))}
    edges = np.linspace(0.5, 2.9, 61)
    lo, hi = stress_extent_windows(q, (0.0, 0.0), 1.5, edges)
    tc = window_centres()
    b_mean = 2.0 + 0.5 * np.cos(tc) * math.sin(math.pi / 18) / (math.pi / 18)
    assert np.allclose(lo, 1.0, atol=0.05)
    assert np.allclose(hi, b_mean, atol=0.06)
    assert hi.max() - hi.min() > 0.9          # the zone's shape is seen (exact: 0.99)


def test_amplitude_extent_windows_find_the_support_of_the_wrinkles():
    """w = f(r) cos(24 theta) + a tilt (twice the wrinkles' amplitude; its curvature over a
    20-deg window leaves < 0.04 x the peak after the linear detrend) + an axisymmetric
    part, f = sin^2 on 1.2 < r < 2.0: the amplitude (rms after removing the linear trend
    in theta) is >= 0.1 x peak on r in [1.2 + 0.8 a, 2.0 - 0.8 a], sin^2(pi a) = 0.1."""
    def f(r):
        return np.where((r > 1.2) & (r < 2.0), np.sin(math.pi * (r - 1.2) / 0.8) ** 2, 0.0)

    def wfun(p):
        r, th = np.hypot(p[0], p[1]), np.arctan2(p[1], p[0])
        return 1e-3 * f(r) * np.cos(24 * th) + 2e-3 * p[0] + 0.02 * r**2

    radii = np.linspace(0.8, 2.6, 361)
    lo, hi, peak = amplitude_extent_windows(wfun, (0.0, 0.0), radii)
    a = math.asin(math.sqrt(0.1)) / math.pi
    step = radii[1] - radii[0]
    assert np.allclose(lo, 1.2 + 0.8 * a, atol=2 * step)
    assert np.allclose(hi, 2.0 - 0.8 * a, atol=2 * step)
    # rms of cos at the peak (f = 1): 1e-3 / sqrt(2), up to the part of a window's 1.33
    # periods that its linear trend in theta takes up (< 8 % of the rms for any phase)
    assert np.all(np.abs(peak / (1e-3 / math.sqrt(2)) - 1.0) < 0.08)


def test_polar_zone_membership_windows_and_hoop_mean():
    """A zone 1 < r < 2 in the upper half plane only: points, window means, and the
    area-mean of a Lamé hoop stress over it (closed form: the integral of A - B/r^2 over
    the annulus part, the band |r - R| < exclude left out)."""
    ang = (np.arange(72) + 0.5) * 2 * math.pi / 72
    up = np.sin(ang) > 0
    drop = {"center": [0.0, 0.0], "wrinkled_zone": {"per_direction": {
        "angle": ang[up].tolist(), "L_I": [1.0] * int(up.sum()), "L_O": [2.0] * int(up.sum())}}}
    zone = PolarZone.from_tension_field(drop, 1.0)
    assert PolarZone.from_tension_field({"center": [0, 0], "wrinkled_zone": None}, 1.0) is None
    assert zone.contains(np.array([0.0, 0.0, 0.0, 1.5]), np.array([1.5, -1.5, 2.5, 0.1])
                         ).tolist() == [True, False, False, True]
    lo, hi = zone.windows()
    half = np.sin(window_centres()) > 0
    assert np.allclose(lo[half], 1.0) and np.allclose(hi[half], 2.0)
    assert np.all(np.isnan(lo[~half]))
    A, B, R, ex = 0.3, 0.5, 1.0, 0.2
    q, _, _ = _lame_q((0.0, 0.0), A, B, n=200000)
    out = hoop_in_zone(q, zone, R, ex, scale=2.0)
    r0, r1 = R + ex, 2.0                                   # the zone minus the band
    exact = (A * (r1**2 - r0**2) / 2 - B * math.log(r1 / r0)) / ((r1**2 - r0**2) / 2) / 2.0
    assert out["mean_over_S"] == pytest.approx(exact, abs=0.01)
    assert out["area"] == pytest.approx(0.5 * math.pi * (r1**2 - r0**2), rel=0.02)
