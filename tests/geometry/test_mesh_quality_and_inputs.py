"""Element quality bounds; input validation; the gmsh import guard."""

from __future__ import annotations

import importlib

import pytest

from fvkfem.errors import FvkError, InputError
from fvkfem.geometry import Annulus, Circle, Disc, MeshSpec, Sector, mesh_quality
from fvkfem.geometry.gmsh_import import GMSH_LIBS_MESSAGE, GmshImportError, import_gmsh


@pytest.mark.parametrize("name", ["disc", "two_drops", "annulus", "sector",
                                  "annular_sector"])
def test_element_quality(bundles, name):
    b = bundles[name]
    q = mesh_quality(b.points, b.triangles_ccw)
    # measured: min angle 32-36 deg, min gamma 0.61-0.64, mean gamma 0.98
    assert q.min_angle_deg > 25.0
    assert q.max_angle_deg < 120.0
    assert q.min_gamma > 0.5
    assert q.mean_gamma > 0.95


@pytest.mark.parametrize("make", [
    lambda: Disc(2.0, [Circle((1.5, 0.0), 0.6)]),                 # crosses the edge
    lambda: Disc(4.0, [(0.0, 0.0, 1.0), (1.5, 0.0, 1.0)]),        # circles intersect
    lambda: Annulus(0.5, 4.0, [((0.6, 0.0), 0.5)]),               # crosses the hole
    lambda: Annulus(2.0, 1.0),
    lambda: Sector(4.0, 7.0),
    lambda: Sector(4.0, 1.0, radii=(5.0,)),
    lambda: MeshSpec(h_far=-1.0),
    lambda: MeshSpec(h_far=1.0, refinement=0.0),
])
def test_invalid_inputs_raise_input_error(make):
    with pytest.raises(InputError):
        make()


def test_nested_circles_allowed():
    Disc(4.0, [(0.0, 0.0, 1.0), (0.0, 0.0, 2.0)])
    Annulus(0.5, 4.0, [((0.0, 0.0), 1.0), ((2.5, 0.0), 0.5)])


@pytest.mark.parametrize("exc", [
    OSError("libGLU.so.1: cannot open shared object file: No such file or directory"),
    ImportError("libXft.so.2: cannot open shared object file"),
])
def test_gmsh_import_guard(monkeypatch, exc):
    real = importlib.import_module

    def fake(name, *a, **k):
        if name == "gmsh":
            raise exc
        return real(name, *a, **k)

    monkeypatch.setattr(importlib, "import_module", fake)
    with pytest.raises(GmshImportError) as info:
        import_gmsh()
    msg = str(info.value)
    assert GMSH_LIBS_MESSAGE in msg and str(exc) in msg
    assert ("the gmsh wheel needs libGLU/libGL/libXrender/libXcursor/libXft/libXinerama/"
            "libfontconfig") in msg
    assert ("apt-get install libglu1-mesa libxrender1 libxcursor1 libxft2 libxinerama1 "
            "libfontconfig1") in msg and "scripts/setup.sh" in msg
    assert isinstance(info.value, ImportError) and isinstance(info.value, FvkError)


def test_geometry_from_scene():
    import math
    from types import SimpleNamespace as NS

    from fvkfem.geometry import geometry_from_scene

    drop = NS(radius=1.0, center=(0.0, 0.0))
    g = geometry_from_scene(NS(outer_radius_nd=8.0, inner_radius_nd=None, drops_nd=(drop,)))
    assert isinstance(g, Disc) and g.circles == (Circle((0.0, 0.0), 1.0),)
    g = geometry_from_scene(NS(outer_radius_nd=8.0, inner_radius_nd=0.5, drops_nd=()))
    assert isinstance(g, Annulus) and g.R_in == 0.5
    g = geometry_from_scene(NS(outer_radius_nd=8.0, inner_radius_nd=None, drops_nd=(drop,)),
                            sector_angle_deg=45.0)
    assert isinstance(g, Sector) and g.angle == pytest.approx(math.pi / 4) and g.radii == (1.0,)
    off = NS(radius=1.0, center=(2.0, 0.0))
    with pytest.raises(InputError):
        geometry_from_scene(NS(outer_radius_nd=8.0, inner_radius_nd=None, drops_nd=(off,)),
                            sector_angle_deg=45.0)


def test_cache_hit_works_without_gmsh(tmp_path, monkeypatch):
    from fvkfem.geometry import build_mesh

    geom, spec = Disc(2.0, [Circle((0.0, 0.0), 1.0)]), MeshSpec(h_far=0.3, h_contact=0.1)
    a = build_mesh(geom, spec, cache_dir=tmp_path)
    real = importlib.import_module

    def fake(name, *args, **kw):
        if name == "gmsh":
            raise OSError("libGL.so.1: cannot open shared object file")
        return real(name, *args, **kw)

    monkeypatch.setattr(importlib, "import_module", fake)
    b = build_mesh(geom, spec, cache_dir=tmp_path)
    assert b.source == "cache" and (a.mesh.p == b.mesh.p).all()
    with pytest.raises(GmshImportError, match="libGL.so.1"):
        build_mesh(geom, spec.refined(1.5), cache_dir=tmp_path)


def test_sector_auto_with_a_non_morley_element_is_refused_before_meshing():
    """Cyclic sectors exist for Morley only: auto resolving to one with Argyris or HHJ is
    an input error naming the key (it was an internal error in the setup), and auto on a
    stable scene (no critical m) stays the full sheet for any element."""
    from types import SimpleNamespace as NS   # as the tests above

    from fvkfem.workflow.mesh import sector_angle   # the workflow layer, this test only

    def scene(element):
        return NS(sector="auto", discretization=NS(element=element))
    assert sector_angle(scene("morley"), NS(critical_m=23)) == pytest.approx(360 / 23)
    for element in ("argyris", "hhj"):
        with pytest.raises(InputError, match="Morley element only") as exc:
            sector_angle(scene(element), NS(critical_m=23))
        assert exc.value.path == "discretization.sector"
        assert sector_angle(scene(element), NS(critical_m=None)) is None
