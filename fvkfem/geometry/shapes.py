"""Geometry descriptions of the meshed domains (nondimensional).

All lengths are **nondimensional**, in units of a length scale chosen by the caller
(fvkfem uses the contact-line radius R of the first drop, so a drop of radius R has
radius 1.0 here). The physical length scale travels separately
(``build_mesh(..., length_scale=R)``) and never changes the mesh.

Shapes:

* :class:`Disc` — a disc of radius ``R_out`` centred at the origin, with zero or more
  embedded contact-line circles (:class:`Circle`, any centre) which become mesh edges;
  the region inside circle *i* is the subdomain ``wet_i``.
* :class:`Annulus` — ``R_in < r < R_out`` with optional embedded circles (each must
  either avoid the hole or enclose it).
* :class:`Sector` — the disc sector (``R_in = 0``) or annular sector ``R_in < r < R_out``,
  ``0 <= theta <= angle``, with contact-line arcs at radii ``radii`` (centred at the
  origin) and periodic sides, for cyclic-symmetry runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Union

from fvkfem.errors import InputError

#: relative gap required between curves that must not touch
_GAP = 1e-6


@dataclass(frozen=True)
class Circle:
    """A contact-line circle: ``center`` (x, y) and ``radius`` (nondimensional)."""

    center: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", (float(self.center[0]), float(self.center[1])))
        object.__setattr__(self, "radius", float(self.radius))
        if not (self.radius > 0 and math.isfinite(self.radius)):
            raise InputError(f"circle radius must be positive, got {self.radius}",
                             path="radius", value=self.radius, allowed="> 0")

    @property
    def distance_from_origin(self) -> float:
        return math.hypot(*self.center)


def _check_circles(circles: tuple[Circle, ...], R_in: float, R_out: float) -> None:
    """Circles inside the domain, not touching its edges nor each other (nesting is ok)."""
    gap = _GAP * R_out
    for i, c in enumerate(circles, start=1):
        d = c.distance_from_origin
        if d + c.radius > R_out - gap:
            raise InputError(
                f"contact-line circle {i} (centre {c.center}, radius {c.radius}) is not "
                f"strictly inside the outer edge R_out = {R_out}",
                path=f"circles[{i - 1}]", value=c, allowed="|c| + r < R_out")
        if R_in > 0 and not (d >= c.radius + R_in + gap or c.radius >= d + R_in + gap):
            raise InputError(
                f"contact-line circle {i} (centre {c.center}, radius {c.radius}) touches "
                f"the inner edge R_in = {R_in}: it must avoid or enclose the hole",
                path=f"circles[{i - 1}]", value=c, allowed="disjoint from or enclosing the hole")
    for i, a in enumerate(circles):
        for j in range(i + 1, len(circles)):
            b = circles[j]
            d = math.dist(a.center, b.center)
            disjoint = d >= a.radius + b.radius + gap
            nested = d + min(a.radius, b.radius) <= max(a.radius, b.radius) - gap
            if not (disjoint or nested):
                raise InputError(
                    f"contact-line circles {i + 1} and {j + 1} intersect or touch",
                    path=f"circles[{j}]", value=(a, b), allowed="disjoint or nested circles")


def _as_circles(circles: Any) -> tuple[Circle, ...]:
    out = []
    for c in circles:
        if isinstance(c, Circle):
            out.append(c)
        elif isinstance(c, dict):
            out.append(Circle(tuple(c["center"]), c["radius"]))
        else:  # (cx, cy, r) or ((cx, cy), r)
            if len(c) == 3:
                out.append(Circle((c[0], c[1]), c[2]))
            else:
                out.append(Circle(tuple(c[0]), c[1]))
    return tuple(out)


@dataclass(frozen=True)
class Disc:
    """Disc ``r < R_out`` with embedded contact-line circles."""

    R_out: float
    circles: tuple[Circle, ...] = ()
    kind: str = field(default="disc", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "R_out", float(self.R_out))
        object.__setattr__(self, "circles", _as_circles(self.circles))
        if not self.R_out > 0:
            raise InputError(f"R_out must be positive, got {self.R_out}", path="R_out",
                             value=self.R_out, allowed="> 0")
        _check_circles(self.circles, 0.0, self.R_out)

    @property
    def R_in(self) -> float:
        return 0.0

    @property
    def area(self) -> float:
        """Exact area of the domain (not of its polygonal mesh)."""
        return math.pi * self.R_out ** 2

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "R_out": self.R_out,
                "circles": [[*c.center, c.radius] for c in self.circles]}


@dataclass(frozen=True)
class Annulus:
    """Annulus ``R_in < r < R_out`` with optional embedded circles."""

    R_in: float
    R_out: float
    circles: tuple[Circle, ...] = ()
    kind: str = field(default="annulus", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "R_in", float(self.R_in))
        object.__setattr__(self, "R_out", float(self.R_out))
        object.__setattr__(self, "circles", _as_circles(self.circles))
        if not 0 < self.R_in < self.R_out:
            raise InputError(f"annulus needs 0 < R_in < R_out, got R_in = {self.R_in}, "
                             f"R_out = {self.R_out}", path="R_in", value=self.R_in,
                             allowed="0 < R_in < R_out")
        _check_circles(self.circles, self.R_in, self.R_out)

    @property
    def area(self) -> float:
        return math.pi * (self.R_out ** 2 - self.R_in ** 2)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "R_in": self.R_in, "R_out": self.R_out,
                "circles": [[*c.center, c.radius] for c in self.circles]}


@dataclass(frozen=True)
class Sector:
    """Sector ``R_in < r < R_out``, ``0 <= theta <= angle`` (radians), periodic sides.

    ``R_in = 0`` gives a disc sector with its apex at the origin. ``radii`` are the
    contact-line arcs (circles centred at the origin). The side ``theta = 0`` is
    ``periodic_right`` (the master), ``theta = angle`` is ``periodic_left`` (its image
    under the rotation by ``angle``).
    """

    R_out: float
    angle: float
    R_in: float = 0.0
    radii: tuple[float, ...] = ()
    kind: str = field(default="sector", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "R_out", float(self.R_out))
        object.__setattr__(self, "R_in", float(self.R_in))
        object.__setattr__(self, "angle", float(self.angle))
        object.__setattr__(self, "radii", tuple(float(r) for r in self.radii))
        if not 0 <= self.R_in < self.R_out:
            raise InputError(f"sector needs 0 <= R_in < R_out, got {self.R_in}, {self.R_out}",
                             path="R_in", value=self.R_in, allowed="0 <= R_in < R_out")
        if not 0 < self.angle < 2 * math.pi:
            raise InputError(f"sector angle must be in (0, 2 pi) radians, got {self.angle}",
                             path="angle", value=self.angle, allowed="0 < angle < 2 pi")
        gap = _GAP * self.R_out
        rs = sorted(self.radii)
        if rs != list(self.radii):
            raise InputError("sector radii must be increasing", path="radii",
                             value=self.radii, allowed="increasing")
        bounds = [self.R_in, *rs, self.R_out]
        if any(b - a <= gap for a, b in zip(bounds, bounds[1:])):
            raise InputError(f"sector radii {self.radii} must lie strictly between "
                             f"R_in = {self.R_in} and R_out = {self.R_out} and differ",
                             path="radii", value=self.radii, allowed="R_in < r_1 < ... < R_out")

    @property
    def circles(self) -> tuple[Circle, ...]:
        return tuple(Circle((0.0, 0.0), r) for r in self.radii)

    @property
    def area(self) -> float:
        return 0.5 * self.angle * (self.R_out ** 2 - self.R_in ** 2)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "R_in": self.R_in, "R_out": self.R_out,
                "angle": self.angle, "radii": list(self.radii)}


Geometry = Union[Disc, Annulus, Sector]
