"""The outer edge's polygon: vertices on the circle, or moved out to the circle's area.

A mesh whose outer edge is a polygon inscribed in the circle |x| = R_out misses the area
between chords and arcs: for chords of angles Δθ_i the polygon's fan about the centre has
area ½ R² Σ sin Δθ_i instead of ½ R² Σ Δθ_i, a relative deficit ≈ ⟨Δθ²⟩/6 = O((h/R)²).
Quantities that depend on the domain to first order (the deflection of a clamped plate,
whose shape derivative is an integral over the edge of a function that is constant on the
circle for an axisymmetric state) inherit that O(h²) error whatever the element's order.

:func:`equal_area_outer` moves the outer edge's vertices out radially by one factor

    ρ / R = (Σ Δθ_i / Σ sin Δθ_i)^{1/2},

so that the polygon has the circle's (or the arc's sector's) area: the first-order domain
error then cancels for an axisymmetric state and is reduced for smooth ones; what remains
is the chords' wiggle of zero mean. The vertices stay on one circle (radius ρ), so the
element code that reads the boundary's circle from its vertices (Argyris' exact-circle
frames, ``fvkfem.fem.argyris``) sees a circle of radius ρ. Measured on the clamped-and-held
plate (validation/benchmarks/anchor.md against the anchor run before it): the error of
w(0) falls 2.4-2.9x with Argyris and 11-146x with HHJ at h = 0.1 .. 0.035 and equal DOFs.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from fvkfem.errors import NumericalError

#: the raw mesh's name of the outer edge (``geometry.builders``)
OUTER = "outer_edge"


def outer_scale(points: np.ndarray, segments: np.ndarray) -> float:
    """ρ / R of the module docstring for the edge ``segments`` (2, k) of ``points`` (2, n)
    about the origin (every geometry is centred there)."""
    a, b = points[:, segments[0]], points[:, segments[1]]
    d = np.arctan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1])
    d = np.abs(d)
    return float(math.sqrt(np.sum(d) / np.sum(np.sin(d))))


def equal_area_outer(raw):
    """A copy of the RawMesh ``raw`` with its outer edge's vertices scaled radially by
    :func:`outer_scale`. Raises NumericalError if a triangle would turn over."""
    seg = raw.lines.get(OUTER)
    if seg is None or seg.size == 0:
        return raw
    k = outer_scale(raw.points, seg)
    v = np.unique(seg)
    p = raw.points.copy()
    p[:, v] *= k
    t = raw.triangles
    p0, p1, p2 = (p[:, t[i]] for i in range(3))
    area2 = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p1[1] - p0[1]) * (p2[0] - p0[0])
    if np.any(area2 <= 0):
        raise NumericalError(f"equal-area outer polygon: moving the edge out by a factor "
                             f"{k:.8f} turns {int(np.sum(area2 <= 0))} triangles over (a "
                             "sliver at the edge thinner than the move, ~(k - 1) R_out); use "
                             "outer_polygon: inscribed")
    return replace(raw, points=p)
