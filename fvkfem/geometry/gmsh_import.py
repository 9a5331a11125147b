"""Guarded import of the gmsh Python API.

The gmsh wheel ships ``libgmsh.so`` linked against system GL/X libraries. On a fresh,
minimal machine those may be missing and ``import gmsh`` then fails with an ``OSError`` or
``ImportError`` about e.g. ``libGLU.so.1``. :func:`import_gmsh` turns every such failure
into a :class:`GmshImportError` whose message says what to install.

gmsh is imported lazily (only when a mesh must actually be generated), so reading a cached
mesh works even where gmsh cannot be imported.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from fvkfem.errors import FvkError

#: The exact instruction printed when gmsh cannot be imported (design contract).
GMSH_LIBS_MESSAGE = (
    "the gmsh wheel needs libGLU/libGL/libXrender/libXcursor/libXft/libXinerama/"
    "libfontconfig — on Debian/Ubuntu `apt-get install libglu1-mesa libxrender1 "
    "libxcursor1 libxft2 libxinerama1 libfontconfig1` (or run scripts/setup.sh)"
)


class GmshImportError(FvkError, ImportError):
    """gmsh could not be imported (missing wheel or missing system GL/X libraries)."""


def import_gmsh() -> ModuleType:
    """Import and return the ``gmsh`` module, or raise :class:`GmshImportError`.

    The message contains :data:`GMSH_LIBS_MESSAGE` verbatim, preceded by the original
    error so the missing library is named.
    """
    try:
        return importlib.import_module("gmsh")
    except ModuleNotFoundError as exc:
        if exc.name == "gmsh":
            raise GmshImportError(
                f"cannot import gmsh: the Python package is not installed "
                f"(`pip install gmsh`); note that {GMSH_LIBS_MESSAGE}") from exc
        raise GmshImportError(f"cannot import gmsh ({exc}); {GMSH_LIBS_MESSAGE}") from exc
    except (ImportError, OSError) as exc:
        raise GmshImportError(f"cannot import gmsh ({exc}); {GMSH_LIBS_MESSAGE}") from exc


def gmsh_version() -> str:
    """The installed gmsh version, read from package metadata (does not import gmsh)."""
    from importlib import metadata

    try:
        return metadata.version("gmsh")
    except metadata.PackageNotFoundError:
        return import_gmsh().__version__
