"""Public entry point of fvkfem's meshes: ``build_mesh(geometry, spec) -> MeshBundle``.

Units: geometry and spec lengths are nondimensional (units of the contact-line radius R
of the first drop); ``length_scale`` (metres per unit, i.e. R) is carried along for
output only and does not change the mesh or its cache key.

Example::

    from fvkfem.geometry.meshes import Disc, Circle, default_spec, build_mesh
    geom = Disc(R_out=8.0, circles=[Circle((0.0, 0.0), 1.0)])
    spec = default_spec(R_out=8.0, ell_bc=0.0316, L_I=1.2, L_O=3.0, N=40)
    bundle = build_mesh(geom, spec, length_scale=1e-3)
    bundle.mesh                             # skfem.MeshTri
    bundle.subdomains["wet"], bundle.boundaries["contact_line_1"]

Before meshing, ``check_mesh(spec, geom, max_vertices=..., N=..., L_I=..., L_O=...)``
refuses (``ResolutionError``) a mesh too large or too coarse for the predicted wrinkles;
``estimate(geom, spec)`` gives vertex/edge/DOF counts.

Modules: ``shapes`` (geometries), ``spec`` (MeshSpec, Layers, default_spec), ``accuracy``
(the error model behind ``discretization.tolerance``), ``sizing`` (the size field, numpy +
gmsh), ``budget`` (estimates, checks), ``builders`` (gmsh), ``layered`` (discs and annuli
with stretched layers along circles), ``bundle`` (skfem conversion), ``cache``,
``quality``, ``session`` and ``gmsh_import``.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Optional, Union

from .budget import (MeshEstimate, available_memory, check_mesh, estimate,
                     estimate_vertices, memory_estimate, wrinkle_resolution)
from .builders import BUILDER_VERSION, RawMesh, build_raw
from .bundle import ContactLine, MeshBundle, Periodic, bundle_from_raw, chord_area
from .cache import (cache_key, cache_path, default_cache_dir, key_payload, read_cached,
                    save_raw)
from .from_scene import geometry_from_scene
from .gmsh_import import GMSH_LIBS_MESSAGE, GmshImportError, import_gmsh
from .layered import fit_layers
from .polygon import equal_area_outer
from .quality import Quality, mesh_quality
from .shapes import Annulus, Circle, Disc, Geometry, Sector
from .sizing import size_at
from .spec import Layers, MeshSpec, Ring, default_spec

__all__ = [
    "Annulus", "BUILDER_VERSION", "Circle", "ContactLine", "Disc", "GMSH_LIBS_MESSAGE",
    "Geometry", "GmshImportError", "Layers", "MeshBundle", "MeshEstimate", "MeshSpec",
    "Periodic", "fit_layers",
    "Quality", "RawMesh", "Ring", "Sector", "available_memory", "build_mesh", "cache_key",
    "cache_path", "memory_estimate",
    "check_mesh", "chord_area", "default_cache_dir", "default_spec", "estimate",
    "estimate_vertices", "geometry_from_scene", "import_gmsh", "mesh_quality", "size_at", "wrinkle_resolution",
]


logger = logging.getLogger(__name__)


def build_mesh(geometry: Geometry, spec: MeshSpec, *, length_scale: float = 1.0,
               cache: bool = True, cache_dir: Optional[Union[str, Path]] = None,
               max_vertices: Optional[int] = None,
               msh_path: Optional[Union[str, Path]] = None) -> MeshBundle:
    """Mesh ``geometry`` at the sizes of ``spec`` (or read it from the cache).

    Args:
        geometry: :class:`Disc`, :class:`Annulus` or :class:`Sector` (nondimensional).
        spec: :class:`MeshSpec`, e.g. from :func:`default_spec`.
        length_scale: metres per nondimensional unit (metadata only).
        cache: read/write the on-disk cache (``cache_dir``, else ``$FVKFEM_MESH_CACHE``,
            else ``<repo>/meshes``). A hit returns bit-for-bit the arrays of the build;
            a cached file stored for another request or damaged is not used: the mesh
            is rebuilt and ``bundle.cache_note`` (also logged) says why.
        max_vertices: refuse (``ResolutionError``) before meshing if the estimate is
            larger.
        msh_path: also write the gmsh ``.msh`` (forces a fresh build).

    Raises:
        GmshImportError: gmsh cannot be imported (missing system libraries).
        ResolutionError: the estimate exceeds ``max_vertices``.
        InputError: invalid geometry or spec.
    """
    t0 = time.perf_counter()
    key = cache_key(geometry, spec)
    path = cache_path(geometry, spec, Path(cache_dir) if cache_dir else None) if cache else None
    raw: Optional[RawMesh] = None
    source = "gmsh"
    note = ""
    if path is not None and msh_path is None and path.exists():
        raw, problem = read_cached(path, key_payload(geometry, spec))
        source = "cache" if raw is not None else "gmsh"
        if problem:
            note = f"mesh cache file {path.name}: {problem}; rebuilt by gmsh"
            logger.warning("%s (%s)", note, path)
    if raw is None:
        if max_vertices is not None:
            check_mesh(spec, geometry, max_vertices=max_vertices)
        raw = build_raw(geometry, spec, Path(msh_path) if msh_path else None)
        if path is not None:
            save_raw(path, raw, key_payload(geometry, spec))
    if spec.outer_polygon == "equal_area":
        raw = equal_area_outer(raw)
    bundle = bundle_from_raw(raw, geometry, spec, length_scale)
    bundle.key = key
    bundle.source = source
    bundle.cache_note = note
    bundle.build_time_s = time.perf_counter() - t0
    return bundle
