"""Shared coarse meshes for the geometry tests (built once per session, no repo cache)."""

from __future__ import annotations

import math

import pytest

from fvkfem.geometry import Annulus, Circle, Disc, Sector, build_mesh, default_spec


@pytest.fixture(autouse=True, scope="module")
def _private_cache(tmp_path_factory: pytest.TempPathFactory):
    """Point the mesh cache at a temporary directory (per test module, then restored)."""
    mp = pytest.MonkeyPatch()
    mp.setenv("FVKFEM_MESH_CACHE", str(tmp_path_factory.mktemp("mesh_cache")))
    yield
    mp.undo()


CASES = {
    # one centred drop, wrinkle ring 1.2..2.5 with N = 12
    "disc": (Disc(4.0, [Circle((0.0, 0.0), 1.0)]), dict(R_out=4.0, ell_bc=0.1, L_I=1.2,
                                                          L_O=2.5, N=12)),
    # two off-centre drops of different radii
    "two_drops": (Disc(6.0, [(-2.5, 0.0, 1.0), (2.5, 0.5, 0.8)]), dict(R_out=6.0, ell_bc=0.15)),
    # annulus with an embedded circle enclosing the hole
    "annulus": (Annulus(0.5, 4.0, [((0.0, 0.0), 1.5)]),
                dict(R_out=4.0, ell_bc=0.1, L_I=0.5, L_O=2.0, N=10, R_in=0.5)),
    # disc sector of 60 degrees with the contact-line arc at r = 1
    "sector": (Sector(4.0, math.pi / 3, radii=(1.0,)),
               dict(R_out=4.0, ell_bc=0.1, L_I=1.2, L_O=2.5, N=12)),
    # annular sector of 72 degrees
    "annular_sector": (Sector(4.0, 2 * math.pi / 5, R_in=0.5, radii=(1.0,)),
                       dict(R_out=4.0, ell_bc=0.1, R_in=0.5)),
}


@pytest.fixture(scope="session")
def bundles():
    """name -> MeshBundle for every case of CASES (fresh gmsh builds)."""
    return {name: build_mesh(g, default_spec(**kw), cache=False)
            for name, (g, kw) in CASES.items()}
