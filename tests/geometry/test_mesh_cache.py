"""Reproducibility and the on-disk cache."""

from __future__ import annotations

import os
import time

import numpy as np

from fvkfem.geometry import Circle, Disc, MeshSpec, build_mesh, cache_key, cache_path
from fvkfem.geometry.cache import default_cache_dir

GEOM = Disc(3.0, [Circle((0.4, 0.1), 1.0), Circle((-1.6, -0.5), 0.5)])
SPEC = MeshSpec(h_far=0.2, h_contact=0.05, contact_band=0.1, h_wet=0.1)


def _same(a, b) -> bool:
    ok = np.array_equal(a.mesh.p, b.mesh.p) and np.array_equal(a.mesh.t, b.mesh.t)
    ok &= a.mesh.p.dtype == b.mesh.p.dtype and a.mesh.t.dtype == b.mesh.t.dtype
    ok &= np.array_equal(a.triangles_ccw, b.triangles_ccw)
    ok &= a.subdomains.keys() == b.subdomains.keys() and a.boundaries.keys() == b.boundaries.keys()
    ok &= all(np.array_equal(a.subdomains[k], b.subdomains[k]) for k in a.subdomains)
    ok &= all(np.array_equal(a.boundaries[k], b.boundaries[k]) for k in a.boundaries)
    ok &= all(np.array_equal(x.facets.ori, y.facets.ori)
              for x, y in zip(a.contact_lines, b.contact_lines))
    return bool(ok)


def test_two_builds_are_identical():
    a = build_mesh(GEOM, SPEC, cache=False)
    b = build_mesh(GEOM, SPEC, cache=False)
    assert a.source == b.source == "gmsh"
    assert _same(a, b)
    assert a.mesh.p.tobytes() == b.mesh.p.tobytes()


def test_cache_hit_is_identical_and_faster(tmp_path):
    t0 = time.perf_counter()
    a = build_mesh(GEOM, SPEC, cache_dir=tmp_path)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    b = build_mesh(GEOM, SPEC, cache_dir=tmp_path)
    t_hit = time.perf_counter() - t0
    assert (a.source, b.source) == ("gmsh", "cache")
    assert _same(a, b)
    assert a.mesh.p.tobytes() == b.mesh.p.tobytes()
    assert t_hit < t_build
    # only the final file is left (atomic write: temp + rename)
    files = sorted(os.listdir(tmp_path))
    assert files == [cache_path(GEOM, SPEC, tmp_path).name]
    # also identical to a fresh build without the cache
    assert _same(a, build_mesh(GEOM, SPEC, cache=False))


def test_corrupt_cache_file_is_rebuilt(tmp_path):
    path = cache_path(GEOM, SPEC, tmp_path)
    path.write_bytes(b"not a zip file")
    b = build_mesh(GEOM, SPEC, cache_dir=tmp_path)
    assert b.source == "gmsh"
    assert build_mesh(GEOM, SPEC, cache_dir=tmp_path).source == "cache"


def test_key_depends_on_mesh_inputs_only():
    k = cache_key(GEOM, SPEC)
    assert cache_key(GEOM, SPEC.refined(2.0)) != k
    assert cache_key(Disc(3.0, [Circle((0.4, 0.1), 1.0)]), SPEC) != k
    assert cache_key(GEOM, MeshSpec(h_far=0.2, h_contact=0.05, contact_band=0.1,
                                    h_wet=0.1, notes=("anything",))) == k
    a = build_mesh(GEOM, SPEC, length_scale=1e-3)
    b = build_mesh(GEOM, SPEC, length_scale=2e-3)
    assert a.key == b.key == k and b.source == "cache"
    assert np.allclose(b.points_si(), 2 * a.points_si())


def test_env_var_sets_cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("FVKFEM_MESH_CACHE", str(tmp_path / "c"))
    assert default_cache_dir() == tmp_path / "c"
    build_mesh(GEOM, SPEC)
    assert len(list((tmp_path / "c").glob("disc-*.npz"))) == 1
