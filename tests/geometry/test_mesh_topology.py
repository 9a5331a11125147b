"""Contact lines are mesh edges on the circles; physical groups; skfem validity."""

from __future__ import annotations

import math

import numpy as np
import pytest
from skfem import ElementTriP1, FacetBasis, Functional

from fvkfem.geometry import Sector

EXPECTED = {
    "disc": ({"wet", "wet_1", "dry"}, {"contact_line", "contact_line_1", "outer_edge"}),
    "two_drops": ({"wet", "wet_1", "wet_2", "dry"},
                  {"contact_line", "contact_line_1", "contact_line_2", "outer_edge"}),
    "annulus": ({"wet", "wet_1", "dry"},
                {"contact_line", "contact_line_1", "outer_edge", "inner_edge"}),
    "sector": ({"wet", "wet_1", "dry"}, {"contact_line", "contact_line_1", "outer_edge",
                                         "periodic_left", "periodic_right"}),
    "annular_sector": ({"wet", "wet_1", "dry"},
                       {"contact_line", "contact_line_1", "outer_edge", "inner_edge",
                        "periodic_left", "periodic_right"}),
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_physical_groups_present(bundles, name):
    b = bundles[name]
    subs, bnds = EXPECTED[name]
    bnds = bnds | {"outer"} | ({"inner"} if "inner_edge" in bnds else set())
    assert np.array_equal(b.boundaries["outer"], b.boundaries["outer_edge"])
    assert set(b.subdomains) == subs
    assert set(b.boundaries) == bnds
    assert set(b.mesh.subdomains) == subs and set(b.mesh.boundaries) == bnds
    for k, v in b.subdomains.items():
        assert len(v) > 0, k
    for k, v in b.boundaries.items():
        assert len(v) > 0, k
    # wet and dry partition the elements
    allel = np.concatenate([b.subdomains["wet"], b.subdomains["dry"]])
    assert np.array_equal(np.sort(allel), np.arange(b.nelements))


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_contact_line_facets_are_edges_on_the_circle(bundles, name):
    b = bundles[name]
    m = b.mesh
    for cl in b.contact_lines:
        f = np.asarray(cl.facets)
        # interior facets of the triangle mesh, one wet and one dry triangle each
        if not isinstance(b.geometry, Sector):
            assert np.all(m.f2t[1, f] >= 0)
        verts = np.unique(m.facets[:, f])
        assert np.array_equal(verts, cl.vertices)
        c, R = np.array(cl.circle.center), cl.circle.radius
        r = np.hypot(*(m.p[:, verts] - c[:, None]))
        assert np.max(np.abs(r - R)) <= 1e-12 * R
        # a closed circle: every vertex has two contact-line facets (sectors: arcs)
        counts = np.bincount(m.facets[:, f].ravel(), minlength=m.p.shape[1])[verts]
        if isinstance(b.geometry, Sector):
            assert np.count_nonzero(counts == 1) == 2 and np.all(counts <= 2)
        else:
            assert np.all(counts == 2)
        # side 0 of the oriented boundary is wet
        tri0 = m.f2t[cl.facets.ori, f]
        assert np.all(np.isin(tri0, cl.wet))


def test_contact_line_normals_point_out_of_the_drop(bundles):
    b = bundles["two_drops"]
    for cl in b.contact_lines:
        fb = FacetBasis(b.mesh, ElementTriP1(), facets=cl.facets)
        cx, cy = cl.circle.center

        @Functional
        def length(w):
            return 1.0 + 0.0 * w.x[0]

        @Functional
        def n_dot_er(w):
            dx, dy = w.x[0] - cx, w.x[1] - cy
            return (w.n[0] * dx + w.n[1] * dy) / np.sqrt(dx * dx + dy * dy)

        L = length.assemble(fb)
        assert L == pytest.approx(2 * math.pi * cl.circle.radius, rel=1e-3)
        assert n_dot_er.assemble(fb) / L > 0.999  # chord normals: 1 - O(h^2)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_outer_edge_on_circle_and_skfem_valid(bundles, name):
    b = bundles[name]
    m = b.mesh
    f = b.boundaries["outer_edge"]
    assert np.all(m.f2t[1, f] == -1)
    v = np.unique(m.facets[:, f])
    R = b.geometry.R_out
    assert np.max(np.abs(np.hypot(*m.p[:, v]) - R)) <= 1e-12 * R
    if "inner_edge" in b.boundaries:
        v = np.unique(m.facets[:, b.boundaries["inner_edge"]])
        assert np.max(np.abs(np.hypot(*m.p[:, v]) - b.geometry.R_in)) <= 1e-12
    # the union of named exterior facets is exactly skfem's boundary
    ext = [k for k in b.boundaries if k in ("outer_edge", "inner_edge", "periodic_left",
                                             "periodic_right")]
    named = np.unique(np.concatenate([b.boundaries[k] for k in ext]))
    assert np.array_equal(named, np.sort(m.boundary_facets()))
    # counter-clockwise connectivity, same elements as skfem's sorted t
    t = b.triangles_ccw
    p = m.p
    a2 = ((p[0, t[1]] - p[0, t[0]]) * (p[1, t[2]] - p[1, t[0]])
          - (p[1, t[1]] - p[1, t[0]]) * (p[0, t[2]] - p[0, t[0]]))
    assert np.all(a2 > 0)
    assert np.array_equal(np.sort(t, axis=0), m.t)
    assert m.is_valid()


def test_msh_export_has_physical_names(tmp_path):
    import meshio

    from fvkfem.geometry import Circle, Disc, MeshSpec, build_mesh

    path = tmp_path / "disc.msh"
    build_mesh(Disc(3.0, [Circle((0.5, 0.0), 1.0)]), MeshSpec(h_far=0.4, h_contact=0.2),
               msh_path=path, cache=False)
    names = set(meshio.read(path).field_data)
    assert {"wet", "wet_1", "dry", "contact_line", "contact_line_1", "outer_edge"} <= names
