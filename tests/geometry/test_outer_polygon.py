"""The outer edge's polygon (fvkfem.geometry.polygon): inscribed or of the circle's area.

References are closed forms: a regular n-gon inscribed in the unit circle has the fan area
(n/2) sin(2 pi/n), so the equal-area factor is (2 pi / (n sin(2 pi/n)))^(1/2); a sector of
angle A has area A R^2 / 2. The physics check is the clamped-and-held plate against its 1D
reference (fvkfem.bench.scenes.plate_reference: the axisymmetric FvK ODE, rtol 1e-10)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fvkfem.errors import InputError, NumericalError
from fvkfem.geometry import Disc, MeshSpec, Sector, build_mesh, cache_key
from fvkfem.geometry.builders import RawMesh
from fvkfem.geometry.polygon import equal_area_outer, outer_scale


def _area(mesh) -> float:
    p, t = mesh.p, mesh.t
    a, b, c = p[:, t[0]], p[:, t[1]], p[:, t[2]]
    # skfem sorts each triangle's vertex indices: the orientation is lost, take |area|
    return float(0.5 * np.sum(np.abs((b[0] - a[0]) * (c[1] - a[1])
                                     - (b[1] - a[1]) * (c[0] - a[0]))))


@pytest.mark.parametrize("n", [6, 17, 200])
def test_outer_scale_of_a_regular_polygon_is_its_closed_form(n):
    th = 2 * math.pi * np.arange(n) / n
    pts = np.vstack([np.cos(th), np.sin(th)])
    seg = np.vstack([np.arange(n), (np.arange(n) + 1) % n])
    assert outer_scale(pts, seg) == pytest.approx(
        math.sqrt(2 * math.pi / (n * math.sin(2 * math.pi / n))), rel=1e-13)


def test_equal_area_disc_has_the_circle_area_and_its_vertices_on_one_circle():
    ins = build_mesh(Disc(R_out=2.0), MeshSpec(h_far=0.3), cache=False).mesh
    eq = build_mesh(Disc(R_out=2.0), MeshSpec(h_far=0.3, outer_polygon="equal_area"),
                    cache=False).mesh
    exact = math.pi * 4.0
    deficit = 1.0 - _area(ins) / exact
    assert 1e-4 < deficit < 0.02                      # O((h/R)^2) / 6: ~ 0.0019
    assert _area(eq) == pytest.approx(exact, rel=1e-12)
    b = eq.boundary_nodes()
    r = np.hypot(*eq.p[:, b])
    assert np.ptp(r) < 1e-12 and r[0] > 2.0
    assert np.array_equal(eq.t, ins.t)                # only the edge's vertices moved
    inner = np.setdiff1d(np.arange(eq.p.shape[1]), b)
    assert np.array_equal(eq.p[:, inner], ins.p[:, inner])


def test_equal_area_sector_has_the_sector_area():
    """An annular sector (angle A, R_in = 0.3, a contact arc at 1): the outer arc's
    polygon gets the sector's area A R_out^2 / 2; the inner edge stays inscribed, its fan
    (R_in^2 / 2) sum sin(d theta) over its chords. The periodic sides still match."""
    A = math.radians(40.0)
    b = build_mesh(Sector(3.0, A, R_in=0.3, radii=(1.0,)),
                   MeshSpec(h_far=0.25, outer_polygon="equal_area"), cache=False)
    m = b.mesh
    f = m.boundaries["inner_edge"]
    seg = m.facets[:, getattr(f, "indices", f)]
    pa, pb = m.p[:, seg[0]], m.p[:, seg[1]]
    dth = np.abs(np.arctan2(pa[0] * pb[1] - pa[1] * pb[0], pa[0] * pb[0] + pa[1] * pb[1]))
    inner = 0.5 * 0.3**2 * np.sum(np.sin(dth))
    assert _area(m) == pytest.approx(0.5 * A * 9.0 - inner, rel=1e-12)
    assert b.periodic is not None


def test_cache_key_of_inscribed_meshes_is_unchanged_and_equal_area_has_its_own():
    base = MeshSpec(h_far=0.3)
    assert "outer_polygon" not in base.to_dict()
    assert cache_key(Disc(R_out=2.0), base) != cache_key(
        Disc(R_out=2.0), MeshSpec(h_far=0.3, outer_polygon="equal_area"))


def test_unknown_polygon_is_refused():
    with pytest.raises(InputError, match="outer_polygon"):
        MeshSpec(h_far=0.3, outer_polygon="circumscribed")


def test_a_triangle_that_would_turn_over_is_refused():
    """The square inscribed in the unit circle moves out by (2 pi / 4)^(1/2) = 1.2533. A
    (synthetic) triangle from its vertex (1, 0) to two vertices on the line x = 1.1 is
    counter-clockwise before and turned over after: refused, naming the factor. Without
    it the same square moves."""
    sq = np.array([[1.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, -1.0]])
    edge = np.array([[0, 1, 2, 0], [1, 2, 3, 3]], np.int32)
    fan = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]], np.int32).T
    ok = RawMesh(points=np.c_[sq, [0.0, 0.0]], triangles=fan, lines={"outer_edge": edge})
    assert equal_area_outer(ok).points[0, 0] == pytest.approx(math.sqrt(math.pi / 2))
    pts = np.c_[sq, [1.1, -1.0], [1.1, 1.0]]
    bad = RawMesh(points=pts, triangles=np.array([[0], [4], [5]], np.int32),
                  lines={"outer_edge": edge})
    with pytest.raises(NumericalError, match="1.2533.*turns 1 triangles"):
        equal_area_outer(bad)


def test_equal_area_brings_the_clamped_plate_closer_to_its_1d_reference():
    """Argyris on the clamped-and-held plate (q a^4/(E t^4) = 100) at h = 0.1: the
    inscribed polygon's w(0) error is set by its O(h^2) area deficit (9.0e-4 when written);
    the equal-area polygon removes its first-order part (3.1e-4 when written). Required:
    at least 2x smaller, and below 5e-4."""
    from fvkfem.bench import elements

    ins = elements.run_plate("argyris", 0.1)
    eq = elements.run_plate("argyris", 0.1, outer_polygon="equal_area")
    assert ins["converged"] and eq["converged"] and eq["dofs"] == ins["dofs"]
    assert eq["rel_error_w0"] < 0.5 * ins["rel_error_w0"]
    assert eq["rel_error_w0"] < 5e-4


def test_the_case_key_reaches_the_mesh_of_a_run(tmp_path):
    """``discretization.outer_polygon: equal_area`` in cases/clamped_plate.yaml (Argyris,
    refinement 0.5): the run's w(0) against its 1D reference (errors.vs_axisym_fvk) is
    closer than the inscribed polygon's on the same mesh sizes (+2.3e-4 and -1.4e-4 when
    written; the remaining error has other O(h^2) parts); required |eq| < 0.75 |inscribed|,
    the same DOFs."""
    import yaml

    from fvkfem.cli import main

    root = Path(__file__).resolve().parents[2]
    errs, dofs = {}, {}
    for pol in ("inscribed", "equal_area"):
        c = yaml.safe_load((root / "cases" / "clamped_plate.yaml").read_text())
        c["discretization"].update(element="argyris", refinement=0.5, outer_polygon=pol)
        c["output"] = {"fields": False, "pictures": False}
        f = tmp_path / f"{pol}.yaml"
        f.write_text(yaml.safe_dump(c))
        assert main(["run", str(f), "--out", str(tmp_path / pol), "--quiet"]) == 0
        s = json.loads((tmp_path / pol / "summary.json").read_text())
        errs[pol] = s["errors"]["vs_axisym_fvk"]["center_deflection"]
        dofs[pol] = s["dofs"]
    assert dofs["inscribed"] == dofs["equal_area"]
    assert abs(errs["equal_area"]) < 0.75 * abs(errs["inscribed"]), errs


def test_the_tension_field_model_says_it_keeps_its_inscribed_polygon(tmp_path):
    """``model.tension_field`` meshes its own sheet (workflow.tension_field_spec): a case
    asking for the equal-area polygon gets a diagnostic, not a silent change; without
    the key, none."""
    import yaml

    from fvkfem.case.loader import load_case
    from fvkfem.case.scene import Scene
    from fvkfem.workflow.tension_field import solve_tension_field_2d

    root = Path(__file__).resolve().parents[2]
    c = yaml.safe_load((root / "cases" / "two_drops.yaml").read_text())
    c.pop("continuation", None)
    c["model"] = {"tension_field": True}
    notes = {}
    for pol in ("inscribed", "equal_area"):
        c["discretization"]["outer_polygon"] = pol
        f = tmp_path / f"{pol}.yaml"
        f.write_text(yaml.safe_dump(c))
        tf = solve_tension_field_2d(Scene.from_case(load_case(f)), refinement=0.2,
                                    sensitivity=False, keep_fields=False)
        notes[pol] = [d for d in tf.diagnostics if "outer_polygon" in d]
    assert notes["inscribed"] == []
    assert len(notes["equal_area"]) == 1 and "inscribed" in notes["equal_area"][0]
