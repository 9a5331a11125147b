"""Timing of ~1e4 and ~1e5 vertex meshes (slow; run with -m slow)."""

from __future__ import annotations

import time

import pytest

from fvkfem.geometry import Circle, Disc, build_mesh, default_spec, mesh_quality


@pytest.mark.slow
@pytest.mark.parametrize("refinement", [0.47, 1.47])
def test_timing_quickstart_like(tmp_path, refinement, request):
    if "slow" not in (request.config.getoption("markexpr") or ""):
        pytest.skip("slow: run with -m slow")
    g = Disc(8.0, [Circle((0.0, 0.0), 1.0)])
    spec = default_spec(8.0, 0.0316, 1.2, 3.0, 40, refinement=refinement)
    t0 = time.perf_counter()
    a = build_mesh(g, spec, cache_dir=tmp_path)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    b = build_mesh(g, spec, cache_dir=tmp_path)
    t_hit = time.perf_counter() - t0
    q = mesh_quality(a.points, a.triangles_ccw)
    print(f"\nrefinement {refinement}: {a.nvertices} vertices, build {t_build:.2f} s, "
          f"cache hit {t_hit:.2f} s, min angle {q.min_angle_deg:.1f} deg, "
          f"min gamma {q.min_gamma:.3f}")
    assert b.source == "cache" and t_hit < t_build
    assert q.min_angle_deg > 25.0
