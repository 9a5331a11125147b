"""Mesh-size specification (:class:`MeshSpec`) and its physics-based defaults.

Units: every length here is **nondimensional**, in the same units as the geometry
(fvkfem: the contact-line radius R of the first drop). ``h`` means a target edge length.

The size field that a spec describes (see :mod:`fvkfem.geometry.sizing`) is

    h(x) = min(terms) / refinement

with the terms

* ``h_far`` everywhere (the coarsest size, reached far from every feature);
* near every contact-line circle *i* (centre c_i, radius R_i):
  ``h_contact + grading * max(0, | |x - c_i| - R_i | - contact_band)``;
* inside every wet disc: the cap ``h_wet``;
* near the inner edge (annulus / annular sector) and the outer edge, optional bands
  ``h_inner``/``inner_band`` and ``h_outer``/``outer_band`` of the same form;
* in every wrinkle :class:`Ring` (``r_in <= |x - c| <= r_out``): ``h * r / r_in``
  (``scale_with_radius``, so that the number of elements per wavelength 2 pi r / N is
  constant) or ``h``; outside it the size grows with slope ``grading`` from the value at
  the nearer ring edge.

``grading`` is the slope dh/dd of every transition: a slope s means neighbouring elements
differ in size by a factor of about 1 + s.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from typing import Any, Optional, Sequence

import numpy as np

from fvkfem.errors import InputError

from .accuracy import contact_rule, layer_count

#: The prototype's "m of order 40 at eps^-1 = 1e3" gives N ~ 7 (R / l_bc)^(1/2); used only
#: when the caller has no wrinkle number from the theory.
DEFAULT_WRINKLE_PREFACTOR = 7.0


@dataclass(frozen=True)
class Ring:
    """An annulus ``r_in <= |x - center| <= r_out`` meshed at size ``h`` (at ``r_in``).

    With ``scale_with_radius`` the size grows as ``h * r / r_in`` across the ring (the
    wrinkle wavelength 2 pi r / N grows with r); otherwise it is ``h`` throughout.
    """

    r_in: float
    r_out: float
    h: float
    center: tuple[float, float] = (0.0, 0.0)
    scale_with_radius: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", (float(self.center[0]), float(self.center[1])))
        for name in ("r_in", "r_out", "h"):
            object.__setattr__(self, name, float(getattr(self, name)))
        if not (0 < self.r_in < self.r_out and self.h > 0):
            raise InputError(f"wrinkle ring needs 0 < r_in < r_out and h > 0, got "
                             f"r_in = {self.r_in}, r_out = {self.r_out}, h = {self.h}",
                             path="rings", value=self, allowed="0 < r_in < r_out, h > 0")

    def size_at(self, r: float) -> float:
        """Target size (before refinement) at distance r from the centre, inside the ring."""
        return self.h * (max(r, self.r_in) / self.r_in if self.scale_with_radius else 1.0)


@dataclass(frozen=True)
class Zone:
    """A star-shaped zone about ``center``: ``r_in(θ) <= |x - c| <= r_out(θ)``, meshed at
    ``h r / r_ref`` inside (a wrinkle wavelength 2 pi r / N grows with r).

    The bounding radii are Fourier series r(θ) = a_0 + sum_k (a_k cos kθ + b_k sin kθ),
    coefficients ``(a_0, a_1, b_1, a_2, b_2, ...)`` (θ the polar angle about ``center``),
    so a wrinkled zone that is not a circle (several drops, an off-centre drop) is
    refined where it is and nowhere else. Outside it the size grows with the spec's
    grading from the value at the nearer boundary (distance along the ray).
    """

    center: tuple[float, float]
    r_in: tuple[float, ...]
    r_out: tuple[float, ...]
    h: float
    r_ref: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", (float(self.center[0]), float(self.center[1])))
        object.__setattr__(self, "r_in", tuple(float(v) for v in self.r_in))
        object.__setattr__(self, "r_out", tuple(float(v) for v in self.r_out))
        for name in ("h", "r_ref"):
            object.__setattr__(self, name, float(getattr(self, name)))
        if not (self.h > 0 and self.r_ref > 0 and len(self.r_in) % 2 == 1
                and len(self.r_out) % 2 == 1 and self.r_out[0] > max(self.r_in[0], 0.0)):
            raise InputError(f"zone needs h > 0, r_ref > 0, odd-length Fourier coefficient "
                             f"lists and r_out > r_in on average, got {self}", path="zones",
                             value=self, allowed="see fvkfem.geometry.spec.Zone")

    @staticmethod
    def series(coef: tuple[float, ...], theta: Any) -> Any:
        """r(θ) of the Fourier coefficients ``coef`` (numpy)."""
        th = np.asarray(theta, dtype=float)
        out = np.full(th.shape, coef[0])
        for k in range(1, (len(coef) - 1) // 2 + 1):
            out = out + coef[2 * k - 1] * np.cos(k * th) + coef[2 * k] * np.sin(k * th)
        return out

    def min_size(self) -> float:
        """The smallest size inside the zone (at its smallest inner radius)."""
        lo = float(np.min(self.series(self.r_in, np.linspace(0, 2 * math.pi, 721))))
        return self.h * max(lo, 1e-3 * self.r_ref) / self.r_ref


@dataclass(frozen=True)
class Layers:
    """Structured layers on the sides of a circle: elements stretched along the circle.

    ``n_theta`` elements around the full circle (a multiple of 4; a sector keeps its
    share), layer ``k`` (k = 0 next to the circle) ``h0 growth^k`` thick, ``inside``
    layers towards the centre and ``outside`` layers away from it. Each layer cell (a
    quadrilateral between two radii and two angles) is split into two triangles, so the
    triangles are ``2 pi radius / n_theta`` long along the circle and ``h0 growth^k``
    across it. Used for the bending boundary layers (contact lines, a clamped outer edge,
    the hole of an annulus), whose solutions vary on the layer width across the line and
    on the radius along it.
    """

    center: tuple[float, float]
    radius: float
    n_theta: int
    h0: float
    growth: float = 1.2
    inside: int = 0
    outside: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", (float(self.center[0]), float(self.center[1])))
        for name in ("radius", "h0", "growth"):
            object.__setattr__(self, name, float(getattr(self, name)))
        for name in ("n_theta", "inside", "outside"):
            object.__setattr__(self, name, int(getattr(self, name)))
        if not (self.radius > 0 and self.h0 > 0 and 1.0 <= self.growth <= 2.0
                and self.n_theta >= 4 and self.n_theta % 4 == 0
                and self.inside >= 0 and self.outside >= 0):
            raise InputError(f"layers need radius > 0, h0 > 0, 1 <= growth <= 2, n_theta a "
                             f"positive multiple of 4 and layer counts >= 0, got {self}",
                             path="layers", value=self, allowed="see fvkfem.geometry.Layers")

    def thickness(self, n: int) -> float:
        """Total thickness of ``n`` layers, ``h0 (growth^n - 1) / (growth - 1)``."""
        q = self.growth
        return self.h0 * n if q == 1.0 else self.h0 * (q ** n - 1.0) / (q - 1.0)

    @property
    def r_lo(self) -> float:
        """Inner radius of the layered band."""
        return self.radius - self.thickness(self.inside)

    @property
    def r_hi(self) -> float:
        """Outer radius of the layered band."""
        return self.radius + self.thickness(self.outside)

    @property
    def h_t(self) -> float:
        """Element length along the circle, ``2 pi radius / n_theta``."""
        return 2.0 * math.pi * self.radius / self.n_theta

    def scaled(self, refinement: float) -> "Layers":
        """The layers of a mesh ``refinement`` times finer: ``h0 / refinement``,
        ``n_theta * refinement`` (rounded up to a multiple of 4), the same layer counts
        (so the band is ``refinement`` times thinner and ends at the same size ratio)."""
        if refinement == 1.0:
            return self
        n = max(4, 4 * math.ceil(self.n_theta * refinement / 4.0 - 1e-9))
        return replace(self, h0=self.h0 / refinement, n_theta=n)


#: the outer edge's polygon (``MeshSpec.outer_polygon``)
OUTER_POLYGONS = ("inscribed", "equal_area")


@dataclass(frozen=True)
class MeshSpec:
    """Target mesh sizes (nondimensional lengths). ``None`` switches a term off.

    Fields:
        h_far: coarsest size, everywhere (in particular at an unrefined outer edge).
        h_contact: size on every contact-line circle; held within ``contact_band`` of it.
        contact_band: half-width of the band at ``h_contact`` around each contact line.
        h_wet: size cap inside the wet discs.
        h_inner, inner_band: size and band at the inner edge (annulus, annular sector).
        h_outer, outer_band: size and band at the outer edge (e.g. a clamped slope).
        rings: wrinkle rings (:class:`Ring`), refined to resolve the predicted wrinkles.
        zones: star-shaped wrinkled zones (:class:`Zone`), e.g. designed from a 2D
            tension-field solution (:mod:`fvkfem.workflow.tft_mesh`).
        layers: structured layers (:class:`Layers`) about circles of the geometry
            (contact lines, edges): meshed by transfinite patches, not by the size field,
            which meets them at their tangential size ``h_t``.
        grading: slope of the size away from every refined feature (0 < grading <= 1).
        refinement: divides the whole size field (2 = twice as fine, ~4x the vertices).
        algorithm: gmsh ``Mesh.Algorithm`` (6 = Frontal-Delaunay, 5 = Delaunay).
        outer_polygon: ``inscribed`` (the outer edge's vertices on the circle |x| = R_out)
            or ``equal_area`` (the same vertices moved out radially, all by one factor, so
            that the polygon has the circle's area: :func:`fvkfem.geometry.polygon.
            equal_area_outer`).
    """

    h_far: float
    h_contact: Optional[float] = None
    contact_band: float = 0.0
    h_wet: Optional[float] = None
    h_inner: Optional[float] = None
    inner_band: float = 0.0
    h_outer: Optional[float] = None
    outer_band: float = 0.0
    rings: tuple[Ring, ...] = ()
    zones: tuple[Zone, ...] = ()
    layers: tuple[Layers, ...] = ()
    grading: float = 0.2
    refinement: float = 1.0
    algorithm: int = 6
    outer_polygon: str = "inscribed"
    notes: tuple[str, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "rings", tuple(
            r if isinstance(r, Ring) else Ring(**r) for r in self.rings))
        object.__setattr__(self, "zones", tuple(
            z if isinstance(z, Zone) else Zone(**z) for z in self.zones))
        object.__setattr__(self, "layers", tuple(
            x if isinstance(x, Layers) else Layers(**x) for x in self.layers))
        object.__setattr__(self, "notes", tuple(self.notes))
        for name in ("h_far", "h_contact", "h_wet", "h_inner", "h_outer"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise InputError(f"mesh size {name} must be positive, got {v}",
                                 path=f"mesh.{name}", value=v, allowed="> 0")
        for name in ("contact_band", "inner_band", "outer_band"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise InputError(f"{name} must be >= 0, got {v}", path=f"mesh.{name}",
                                 value=v, allowed=">= 0")
        if not 0 < self.grading <= 1:
            raise InputError(f"grading must be in (0, 1], got {self.grading}",
                             path="mesh.grading", value=self.grading, allowed="(0, 1]")
        if not (math.isfinite(self.refinement) and self.refinement > 0):
            raise InputError(f"refinement must be positive, got {self.refinement}",
                             path="discretization.refinement", value=self.refinement,
                             allowed="> 0")
        if self.outer_polygon not in OUTER_POLYGONS:
            raise InputError(f"outer_polygon {self.outer_polygon!r}",
                             path="discretization.outer_polygon", value=self.outer_polygon,
                             allowed=" | ".join(OUTER_POLYGONS))

    def refined(self, refinement: float) -> "MeshSpec":
        """A copy with another refinement factor."""
        return replace(self, refinement=float(refinement))

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of the fields that define the mesh (``notes`` excluded)."""
        d = asdict(self)
        d.pop("notes")
        d["rings"] = [asdict(r) for r in self.rings]
        if self.zones:
            d["zones"] = [asdict(z) for z in self.zones]
        else:               # meshes without zones keep their cache keys
            d.pop("zones")
        if self.outer_polygon == "inscribed":     # ... and inscribed ones theirs
            d.pop("outer_polygon")
        if self.layers:
            d["layers"] = [asdict(x) for x in self.layers]
        else:               # meshes without layers keep their cache keys
            d.pop("layers")
        return d

    def scaled_layers(self) -> tuple[Layers, ...]:
        """The layers at this spec's refinement (what the builder meshes)."""
        return tuple(x.scaled(self.refinement) for x in self.layers)


def default_spec(R_out: float, ell_bc: float, L_I: Optional[float] = None,
                 L_O: Optional[float] = None, N: Optional[float] = None, *,
                 refinement: float = 1.0, ell_star: Optional[float] = None,
                 center: tuple[float, float] = (0.0, 0.0), R_in: float = 0.0,
                 elements_per_wavelength: float = 10.0, grading: float = 0.2,
                 clamped_slope: bool = False, tolerance: Optional[float] = None,
                 element: str = "morley",
                 contact_lines: Optional[Sequence[tuple[tuple[float, float], float, float]]]
                 = None, ell_edge: Optional[float] = None,
                 ell_inner: Optional[float] = None) -> MeshSpec:
    """Mesh sizes from the physics. All lengths in units of the contact-line radius R.

    With ``tolerance`` (``discretization.tolerance``) the contact lines, a clamped outer
    edge and the hole are sized by the calibrated error model of ``element``
    (:func:`tolerance_spec`, :mod:`fvkfem.geometry.accuracy`); without it, by the fixed
    rules below (kept for direct callers and the benchmarks).

    Args:
        R_out: outer radius R_out / R.
        ell_bc: bendo-capillary length l_bc / R = (B / gamma)^(1/2) / R.
        L_I, L_O: predicted inner and outer radii of the wrinkled zone (theory), from
            ``center``; ``None`` when unwrinkled.
        N: predicted wrinkle number; ``None`` uses ``7 (R / l_bc)^(1/2)`` (prototype).
        refinement: divides every size (2 = twice as fine).
        ell_star: bending boundary-layer width l* / R = (B / T)^(1/2) / R at the contact
            line; ``None`` uses ``ell_bc`` (tension of order gamma).
        R_in: inner radius (annulus); 0 for none.
        elements_per_wavelength: n, elements per wrinkle wavelength in the ring.
        grading: slope of every size transition.
        clamped_slope: refine the outer edge's boundary layer too.

    Rules (before refinement):
        * ``h_contact = min(l*/3, 1/20)``, held in a band ``contact_band = 2 l*`` on both
          sides of every contact line (3 elements per boundary-layer width; at least 126
          chords on a unit circle, area error < 4e-4).
        * ``h_far = R_out / 20`` (coarse far field; the outer edge has >= 125 chords).
        * ``h_wet = min(1/10, h_far)`` inside the wet discs (smooth there on scale R).
        * wrinkle ring ``L_I <= r <= L_O``: ``h = 2 pi r / (N n)``, i.e. ``n`` elements per
          wavelength 2 pi r / N at every radius in the ring (``scale_with_radius``).
        * annulus: ``h_inner = h_contact``, ``inner_band = contact_band`` (the free inner
          edge has a bending boundary layer).
        * ``clamped_slope``: ``h_outer = l*/3``, ``outer_band = 2 l*`` with l* = l_bc
          (the slope condition makes a boundary layer at the outer edge).
        * every transition has slope ``grading`` (default 0.2).
    """
    if not (ell_bc > 0 and R_out > 0):
        raise InputError(f"default_spec needs R_out > 0 and ell_bc > 0, got {R_out}, "
                         f"{ell_bc}", path="ell_bc", value=ell_bc, allowed="> 0")
    ls = float(ell_star) if ell_star is not None else float(ell_bc)
    if tolerance is not None:
        lines = list(contact_lines) if contact_lines is not None else [(center, 1.0, ls)]
        base = tolerance_spec(R_out, lines, tolerance, element, refinement=refinement,
                              grading=grading, R_in=R_in,
                              ell_edge=(ell_edge or ell_bc) if clamped_slope else None,
                              ell_inner=(ell_inner or ls) if R_in > 0 else None)
        rings, notes = _rings(ell_bc, L_I, L_O, N, center, elements_per_wavelength)
        return replace(base, rings=rings, notes=base.notes + notes)
    notes = [f"l* = {ls:.4g} R (" + ("given" if ell_star is not None else "= l_bc") + ")"]
    h_contact = min(ls / 3.0, 1.0 / 20.0)
    h_far = R_out / 20.0
    h_wet = min(0.1, h_far)
    rings, ring_notes = _rings(ell_bc, L_I, L_O, N, center, elements_per_wavelength)
    notes += ring_notes
    h_inner = h_contact if R_in > 0 else None
    inner_band = 2.0 * ls if R_in > 0 else 0.0
    h_outer = min(ell_bc / 3.0, h_far) if clamped_slope else None
    outer_band = 2.0 * ell_bc if clamped_slope else 0.0
    return MeshSpec(h_far=h_far, h_contact=h_contact, contact_band=2.0 * ls, h_wet=h_wet,
                    h_inner=h_inner, inner_band=inner_band, h_outer=h_outer,
                    outer_band=outer_band, rings=rings, grading=grading,
                    refinement=refinement, notes=tuple(notes))


def _rings(ell_bc: float, L_I: Optional[float], L_O: Optional[float], N: Optional[float],
           center: tuple[float, float], per_wavelength: float
           ) -> tuple[tuple[Ring, ...], tuple[str, ...]]:
    """The wrinkle ring ``L_I <= r <= L_O``: ``per_wavelength`` elements per 2 pi r / N."""
    if L_I is None or L_O is None or not L_O > L_I:
        return (), ()
    notes = []
    if N is None:
        N = DEFAULT_WRINKLE_PREFACTOR * (1.0 / ell_bc) ** 0.5
        notes.append(f"N = 7 (R/l_bc)^(1/2) = {N:.3g} (no theory value given)")
    h_ring = 2.0 * math.pi * L_I / (N * per_wavelength)
    notes.append(f"wrinkle ring {L_I:.4g}..{L_O:.4g} R, N = {N:.4g}, "
                 f"{per_wavelength:g} elements per wavelength")
    return (Ring(L_I, L_O, h_ring, center=center, scale_with_radius=True),), tuple(notes)


def tolerance_spec(R_out: float, contact_lines: Sequence[tuple[tuple[float, float], float,
                                                                float]],
                   tolerance: float, element: str, *, refinement: float = 1.0,
                   grading: float = 0.2, R_in: float = 0.0,
                   ell_edge: Optional[float] = None,
                   ell_inner: Optional[float] = None) -> MeshSpec:
    """Sizes that meet ``tolerance`` with ``element`` (:mod:`fvkfem.geometry.accuracy`).

    ``contact_lines``: (centre, radius, l*) per drop (units of R); ``ell_edge``: the
    bending layer of a clamped outer edge, (B/T_out)^(1/2) (None: slope free, no layer);
    ``ell_inner``: that of the hole of an annulus (None: no hole).

    Rules (before refinement), with x_t, x_r, x_c from :func:`~fvkfem.geometry.accuracy.contact_rule`:

    * layered elements (HHJ, Argyris): every contact line gets :class:`Layers` on both
      sides: ``n_theta = 2 pi / x_t`` around, first layer ``min(x_r l*, x_w w)`` (w =
      max(2 l*, 0.02 R) the analysis' fit window), growth q, as many
      layers as take the layer thickness to the tangential size ``x_t R``; a clamped
      outer edge and the hole get the same layers on their inner / outer side (with their
      own l, at least as many elements around as the far field has);
    * Morley: the isotropic size ``min(x_c l*, x_w w, x_t R)`` at the line in a band of
      ``band l*`` (the thinnest l* of the drops), the same at a clamped edge and the hole;
    * ``h_far = R_out / 20``, ``h_wet = min(R / 10, h_far)``; ``grading`` everywhere.
    """
    rule = contact_rule(element, tolerance)
    h_far = R_out / 20.0
    notes = [f"tolerance {tolerance:g} ({element}): " + (
        f"layers, {rule.n_theta} around, first layer {rule.h0_over_ell:.3g} l*, growth "
        f"{rule.growth:g}" if rule.layered else
        f"isotropic, {rule.h_over_ell:.3g} l* at the line in a band of "
        f"{rule.band_over_ell:g} l*, at most {rule.h_t_over_R:.3g} R along it")]
    kw: dict[str, Any] = {}
    layers: list[Layers] = []
    if rule.layered:
        for c, r, ell in contact_lines:
            h0, h_t = rule.across(ell, r), rule.h_t_over_R * r
            m = layer_count(h0, h_t, rule.growth)
            layers.append(Layers(c, r, rule.n_theta, h0, rule.growth, m, m))
        n_far = 4 * math.ceil(2 * math.pi * R_out / h_far / 4)
        if ell_edge is not None:
            h0 = rule.across(ell_edge, R_out)
            n = max(rule.n_theta, n_far)
            m = layer_count(h0, 2 * math.pi * R_out / n, rule.growth)
            layers.append(Layers((0.0, 0.0), R_out, n, h0, rule.growth, m, 0))
        if ell_inner is not None and R_in > 0:
            h0 = rule.across(ell_inner, R_in)
            n = max(rule.n_theta, 4 * math.ceil(2 * math.pi * R_in / h_far / 4))
            m = layer_count(h0, 2 * math.pi * R_in / n, rule.growth)
            layers.append(Layers((0.0, 0.0), R_in, n, h0, rule.growth, 0, m))
    else:
        def iso(ell: float, radius: float) -> tuple[float, float]:
            return min(rule.across(ell, radius), rule.h_t_over_R * radius, h_far), \
                rule.band_over_ell * ell
        if contact_lines:
            ell = min(e for _, _, e in contact_lines)
            kw["h_contact"], kw["contact_band"] = iso(ell, min(r for _, r, _ in
                                                               contact_lines))
        if ell_edge is not None:
            kw["h_outer"], kw["outer_band"] = iso(ell_edge, R_out)
        if ell_inner is not None and R_in > 0:
            kw["h_inner"], kw["inner_band"] = iso(ell_inner, R_in)
    return MeshSpec(h_far=h_far, h_wet=min(0.1, h_far), layers=tuple(layers),
                    grading=grading, refinement=refinement, notes=tuple(notes), **kw)
