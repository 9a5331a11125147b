"""Geometry of a nondimensional scene (:class:`fvkfem.case.scene.Scene`), duck-typed.

Reads only ``outer_radius_nd``, ``inner_radius_nd`` and ``drops_nd`` (each with
``radius`` and ``center``), all in units of the scene's ``length_scale``.
"""

from __future__ import annotations

import math
from typing import Any, Optional

from fvkfem.errors import InputError

from .shapes import Annulus, Circle, Disc, Geometry, Sector


def geometry_from_scene(scene: Any, sector_angle_deg: Optional[float] = None) -> Geometry:
    """Disc / annulus (or, with ``sector_angle_deg``, a sector) of a scene.

    A sector needs every drop centred at the origin (cyclic symmetry).
    """
    R_out = float(scene.outer_radius_nd)
    R_in = scene.inner_radius_nd
    circles = tuple(Circle(tuple(d.center), d.radius) for d in scene.drops_nd)
    if sector_angle_deg is not None:
        if any(c.center != (0.0, 0.0) for c in circles):
            raise InputError("a sector needs every drop centred at the origin",
                             path="discretization.sector", value=sector_angle_deg,
                             allowed="none (off-centre drops)")
        return Sector(R_out, math.radians(sector_angle_deg), R_in=float(R_in or 0.0),
                      radii=tuple(sorted(c.radius for c in circles)))
    if R_in:
        return Annulus(float(R_in), R_out, circles)
    return Disc(R_out, circles)
