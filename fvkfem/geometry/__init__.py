"""Geometry: gmsh mesh builders (discs, annuli, sectors), physics-based sizes, cache.

The public API lives in :mod:`fvkfem.geometry.meshes` (re-exported here). Importing this
package does not import gmsh; gmsh is imported when a mesh is actually generated.
"""

from .meshes import *  # noqa: F401,F403
from .meshes import __all__  # noqa: F401
