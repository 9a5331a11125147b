"""Sectors: periodic sides match under the rotation; contact-line arcs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fvkfem.geometry import MeshSpec, Sector, build_mesh


@pytest.mark.parametrize("name", ["sector", "annular_sector"])
def test_periodic_pairs_match_under_rotation(bundles, name):
    b = bundles[name]
    per = b.periodic
    assert per is not None and per.angle == b.geometry.angle
    p = b.mesh.p
    c, s = math.cos(per.angle), math.sin(per.angle)
    rot = np.array([[c, -s], [s, c]]) @ p[:, per.right]
    assert np.max(np.abs(rot - p[:, per.left])) <= 1e-12 * b.geometry.R_out
    m = b.mesh
    left = np.unique(m.facets[:, b.boundaries["periodic_left"]])
    right = np.unique(m.facets[:, b.boundaries["periodic_right"]])
    assert np.array_equal(np.sort(per.left), left)
    assert np.array_equal(np.sort(per.right), right)
    # right side on theta = 0, left side on theta = angle
    assert np.max(np.abs(p[1, right])) <= 1e-14 and np.all(p[0, right] >= 0)
    assert np.max(np.abs(np.arctan2(p[1, left], p[0, left])[np.hypot(*p[:, left]) > 0]
                         - per.angle)) <= 1e-12
    # facet pairs: the rotated right facet is the left facet
    fm = lambda f: 0.5 * (p[:, m.facets[0, f]] + p[:, m.facets[1, f]])  # noqa: E731
    assert len(per.facets_left) == len(per.facets_right) == len(b.boundaries["periodic_left"])
    assert np.max(np.abs(np.array([[c, -s], [s, c]]) @ fm(per.facets_right)
                         - fm(per.facets_left))) <= 1e-12 * b.geometry.R_out
    if b.geometry.R_in == 0:  # the apex maps to itself
        apex = np.flatnonzero(np.hypot(*p) == 0)
        assert len(apex) == 1 and apex[0] in per.left and apex[0] in per.right


def test_wide_sector_with_two_arcs():
    g = Sector(3.0, 1.2 * math.pi, R_in=0.3, radii=(1.0, 2.0))
    b = build_mesh(g, MeshSpec(h_far=0.3, h_contact=0.1, h_inner=0.1), cache=False)
    assert {"wet_1", "wet_2", "dry"} <= set(b.subdomains)
    p = b.mesh.p
    for cl in b.contact_lines:
        r = np.hypot(*p[:, cl.vertices])
        assert np.max(np.abs(r - cl.circle.radius)) <= 1e-12 * cl.circle.radius
    per = b.periodic
    c, s = math.cos(g.angle), math.sin(g.angle)
    rot = np.array([[c, -s], [s, c]]) @ p[:, per.right]
    assert np.max(np.abs(rot - p[:, per.left])) <= 1e-12 * g.R_out
    area = 0.5 * np.abs(
        (p[0, b.mesh.t[1]] - p[0, b.mesh.t[0]]) * (p[1, b.mesh.t[2]] - p[1, b.mesh.t[0]])
        - (p[1, b.mesh.t[1]] - p[1, b.mesh.t[0]]) * (p[0, b.mesh.t[2]] - p[0, b.mesh.t[0]]))
    assert area.sum() == pytest.approx(g.area, rel=3e-3)
