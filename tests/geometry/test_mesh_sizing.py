"""Sizes: refinement scaling, estimate accuracy, the wrinkle ring's edge lengths."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fvkfem.errors import ResolutionError
from fvkfem.geometry import (Circle, Disc, MeshSpec, Ring, build_mesh, check_mesh,
                             default_spec, estimate_vertices, size_at, wrinkle_resolution)
from fvkfem.geometry.quality import edge_lengths



@pytest.mark.parametrize("name", ["disc", "two_drops", "annulus", "sector",
                                  "annular_sector"])
def test_estimate_predicts_vertex_count(bundles, name):
    b = bundles[name]
    est = estimate_vertices(b.spec, b.geometry)
    assert est == pytest.approx(b.nvertices, rel=0.12)


def test_refinement_scales_vertices_as_square():
    g = Disc(3.0, [Circle((0.0, 0.0), 1.0)])
    spec = default_spec(3.0, 0.2, 1.2, 2.2, 10)
    n1 = build_mesh(g, spec, cache=False).nvertices
    n2 = build_mesh(g, spec.refined(2.0), cache=False).nvertices
    assert 3.5 < n2 / n1 < 4.3
    assert estimate_vertices(spec.refined(2.0), g) / estimate_vertices(spec, g) == \
        pytest.approx(4.0, rel=0.02)


def test_wrinkle_ring_has_target_edge_lengths(bundles):
    b = bundles["disc"]
    ring = b.spec.rings[0]
    m = b.mesh
    e = m.facets
    mid = 0.5 * (m.p[:, e[0]] + m.p[:, e[1]])
    r = np.hypot(*mid)
    inside = (r > ring.r_in + 0.05) & (r < ring.r_out - 0.05)
    ratio = edge_lengths(m.p, e[:, inside]) / (ring.h * r[inside] / ring.r_in)
    assert 0.85 < np.median(ratio) < 1.15, np.median(ratio)
    assert np.percentile(ratio, 95) < 1.35
    # >= 10 elements per wavelength 2 pi r / N for the typical (median) edge
    N = 12  # conftest CASES["disc"]
    per_lambda = (2 * math.pi * r[inside] / N) / edge_lengths(m.p, e[:, inside])
    assert np.median(per_lambda) >= 9.0
    # size field itself: exactly 10 per wavelength in the ring
    worst, _ = wrinkle_resolution(b.spec, b.geometry, N, ring.r_in, ring.r_out)
    assert worst == pytest.approx(10.0, rel=1e-9)


def test_contact_band_edges(bundles):
    b = bundles["disc"]
    m = b.mesh
    f = np.asarray(b.boundaries["contact_line_1"])
    h = edge_lengths(m.p, m.facets[:, f])
    assert np.median(h) == pytest.approx(b.spec.h_contact, rel=0.05)


def test_size_field_rules():
    g = Disc(5.0, [Circle((0.0, 0.0), 1.0)])
    s = MeshSpec(h_far=0.5, h_contact=0.01, contact_band=0.05, h_wet=0.1, grading=0.2,
                 rings=(Ring(1.5, 3.0, 0.02),), refinement=2.0)
    h = lambda x: float(size_at(g, s, x, 0.0))  # noqa: E731
    assert h(1.0) == pytest.approx(0.005)
    assert h(1.04) == pytest.approx(0.005)
    assert h(0.5) == pytest.approx(0.05)                # wet cap
    assert h(2.0) == pytest.approx(0.02 * 2.0 / 1.5 / 2)  # ring, h ~ r
    assert h(4.9) == pytest.approx((0.04 + 0.2 * 1.9) / 2)  # still graded from the ring
    assert float(size_at(g, MeshSpec(h_far=0.5, h_contact=0.01), 4.9, 0.0)) == 0.5  # far
    assert h(3.5) == pytest.approx((0.04 + 0.2 * 0.5) / 2)  # grading out of the ring


def test_check_mesh_refuses_too_large_and_too_coarse():
    g = Disc(8.0, [Circle((0.0, 0.0), 1.0)])
    spec = default_spec(8.0, 0.01, 1.2, 4.0, 80)
    with pytest.raises(ResolutionError, match="mesh too large"):
        check_mesh(spec, g, max_vertices=10_000)
    with pytest.raises(ResolutionError, match="mesh too large"):
        build_mesh(g, spec, max_vertices=10_000)
    coarse = MeshSpec(h_far=0.4, h_contact=0.05)
    with pytest.raises(ResolutionError, match=r"too coarse.*refinement >= \d"):
        check_mesh(coarse, g, N=40, L_I=1.2, L_O=3.0)
    est = check_mesh(spec, g, max_vertices=10**7, N=80, L_I=1.2, L_O=4.0)
    assert est.vertices > 10_000


def test_default_spec_rules():
    s = default_spec(8.0, 0.03, 1.2, 3.0, 40, refinement=1.5)
    assert s.h_contact == pytest.approx(0.01)
    assert s.contact_band == pytest.approx(0.06)
    assert s.h_far == pytest.approx(0.4)
    assert s.h_wet == pytest.approx(0.1)
    assert s.rings[0].h == pytest.approx(2 * math.pi * 1.2 / 400)
    assert s.refinement == 1.5 and s.h_inner is None
    s2 = default_spec(8.0, 0.03, ell_star=0.06, R_in=0.5, clamped_slope=True)
    assert s2.h_contact == pytest.approx(0.02) and s2.h_inner == s2.h_contact
    assert s2.h_outer == pytest.approx(0.01) and s2.rings == ()
    s3 = default_spec(8.0, 0.01, 1.2, 3.0)  # no N: prototype prefactor
    assert s3.rings[0].h == pytest.approx(2 * math.pi * 1.2 / (70 * 10))


def test_no_azimuthal_imprint_in_the_ring(bundles):
    """The vertex density on the wrinkle ring has no azimuthal mode above the noise."""
    b = bundles["disc"]
    p = b.points
    r, th = np.hypot(*p), np.arctan2(p[1], p[0])
    sel = (r > 1.25) & (r < 2.45)
    n = int(sel.sum())
    ms = np.arange(1, 61)
    amp = np.abs(np.exp(1j * np.outer(ms, th[sel])).sum(axis=1)) / n
    assert amp.max() < 4.0 / np.sqrt(n), (ms[amp.argmax()], amp.max(), 1 / np.sqrt(n))


def test_dof_estimate(bundles):
    from fvkfem.geometry import estimate

    b = bundles["disc"]
    est = estimate(b.geometry, b.spec)
    actual = (b.nvertices + b.nedges) + 2 * (b.nvertices + b.nedges)  # Morley w + P2 u
    assert est.dofs("morley", "p2") == pytest.approx(actual, rel=0.12)
