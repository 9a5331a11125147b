"""Subdomain areas against the exact discs; the chord error falls as h^2."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fvkfem.geometry import Annulus, Circle, Disc, MeshSpec, build_mesh


def _areas(b):
    p, t = b.points, b.triangles_ccw
    a = 0.5 * ((p[0, t[1]] - p[0, t[0]]) * (p[1, t[2]] - p[1, t[0]])
               - (p[1, t[1]] - p[1, t[0]]) * (p[0, t[2]] - p[0, t[0]]))
    return {k: float(a[v].sum()) for k, v in b.subdomains.items()}


def _chord_defect(R, n):
    """Exact area minus inscribed-polygon area for n chords on a circle of radius R."""
    return math.pi * R ** 2 - 0.5 * n * R ** 2 * math.sin(2 * math.pi / n)


@pytest.mark.parametrize("name", ["disc", "two_drops", "annulus"])
def test_subdomain_areas(bundles, name):
    b = bundles[name]
    g = b.geometry
    A = _areas(b)
    R_in = getattr(g, "R_in", 0.0)
    n_in = len(b.boundaries["inner_edge"]) if R_in > 0 else 0
    wet_exact = wet_pred = 0.0
    for i, c in enumerate(g.circles, start=1):
        n = len(b.boundaries[f"contact_line_{i}"])
        encloses = R_in > 0 and c.radius > c.distance_from_origin + R_in
        exact = math.pi * c.radius ** 2 - (math.pi * R_in ** 2 if encloses else 0.0)
        # meshed polygons are inscribed: the defect is the chord error of each circle
        pred = exact - _chord_defect(c.radius, n)
        if encloses:
            pred += _chord_defect(R_in, n_in)
        assert A[f"wet_{i}"] == pytest.approx(pred, rel=1e-12)
        assert A[f"wet_{i}"] == pytest.approx(exact, rel=2e-3)
        wet_exact += exact
        wet_pred += pred
    assert A["wet"] == pytest.approx(wet_pred, rel=1e-12)
    dry_exact = g.area - wet_exact
    dry_pred = (math.pi * g.R_out ** 2 - _chord_defect(g.R_out, len(b.boundaries["outer_edge"])))
    dry_pred -= wet_pred
    if R_in > 0:  # the hole's polygon is in neither subdomain
        dry_pred -= math.pi * R_in ** 2 - _chord_defect(R_in, n_in)
    assert A["dry"] == pytest.approx(dry_pred, rel=1e-12)
    assert A["dry"] == pytest.approx(dry_exact, rel=2e-3)


def test_area_error_falls_as_h_squared():
    geom = Disc(2.0, [Circle((0.3, 0.0), 1.0)])
    spec = MeshSpec(h_far=0.5, h_contact=0.25, h_wet=0.5, grading=0.5)
    hs, errs = [], []
    for ref in (1.0, 2.0, 4.0):
        b = build_mesh(geom, spec.refined(ref), cache=False)
        err = abs(_areas(b)["wet"] - math.pi)
        hs.append(2 * math.pi / len(b.boundaries["contact_line_1"]))
        errs.append(err)
    slope = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 1.9 < slope < 2.1, (hs, errs, slope)
