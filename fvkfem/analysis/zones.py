"""Wrinkled zones of a drop as functions of the direction, and their extents in a 2D state.

Without axial symmetry (several drops, an off-centre drop) a drop's wrinkled zone is the
star-shaped region L_I(θ) < |x − c| < L_O(θ) about its centre c, θ the polar angle.

* :class:`PolarZone` — the zone of the 2D tension-field solution (its per-direction
  extents, :mod:`fvkfem.analysis.tension_field_2d`), membership of points, its means over
  angular windows;
* :func:`hoop_in_zone` — the hoop-stress relaxation of an FvK state inside a zone:
  the area-weighted mean of σ_θθ = e_θ·N·e_θ (about the drop's centre) over the
  quadrature points in the zone, the contact line's bending layer left out (TFT: 0);
* :func:`stress_extent_windows` — the stress-based extent per angular window: the
  window's σ_θθ, area-averaged in radial bins, and the interval around the contact line
  where it is compressive (linear interpolation of the sign changes);
* :func:`outer_field_extent_windows` — the outer-field reading per window: the window's
  bin-averaged σ_θθ over the taut band beyond the zone, r ∈ [(L_ref + ρ)/2, 0.98 ρ]
  (L_ref the reference zone's edge in the window, ρ the room along the window before
  the sheet's edge or another drop's zone, :func:`window_room`), fitted by
  σ_θθ = A − B/r² and read as its zero (B/A)^{1/2}: the per-window form of the Lamé fit
  of :mod:`fvkfem.analysis.tension_field` (hoop stress only; the outer field of a 2D
  scene is not Lamé, so the same reading applied to the tension field's own stresses
  says in which windows it stands for the zone's edge);
* :func:`amplitude_extent_windows` — the amplitude-based extent per window: w sampled on
  a polar grid of the window, a linear trend in θ removed at each radius (the smooth
  deflection), the rms over θ is the wrinkle amplitude a(r); the contiguous interval
  around its peak with a(r) >= ``fraction`` x max a.

Windows: ``n`` equal angular windows of width 2π/n about the centre, window j centred on
θ_j = 2π (j + ½)/n. Lengths in the units of the inputs (problem units in fvkfem).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

#: angular windows of the per-direction extents (20 deg: one to two wavelengths of the
#: wrinkles of a drop at eps^-1 = 3e2..3e3, so a window's averages span whole wrinkles)
N_WINDOWS = 18


def window_centres(n: int = N_WINDOWS) -> np.ndarray:
    return 2.0 * np.pi * (np.arange(n) + 0.5) / n


def _window_index(theta: np.ndarray, n: int) -> np.ndarray:
    return np.floor(np.mod(theta, 2.0 * np.pi) / (2.0 * np.pi / n)).astype(int) % n


@dataclass(frozen=True)
class PolarZone:
    """A drop's wrinkled zone per direction: ``L_I[j] < r < L_O[j]`` in the angular bin
    of width 2π/``n_dir`` centred on ``angles[j]`` (bins without data: not wrinkled)."""

    center: tuple[float, float]
    angles: np.ndarray
    L_I: np.ndarray
    L_O: np.ndarray
    n_dir: int

    @classmethod
    def from_tension_field(cls, drop: dict[str, Any], length_scale: float,
                           n_dir: int = 72) -> "PolarZone | None":
        """From one entry of ``TensionField2D.to_dict()["drops"]`` (SI), in units of
        ``length_scale``; None when the tension field has no wrinkled zone there."""
        zone = drop.get("wrinkled_zone")
        if not zone:
            return None
        per = zone["per_direction"]
        L = float(length_scale)
        return cls(tuple(float(c) / L for c in drop["center"]),
                   np.asarray(per["angle"], float), np.asarray(per["L_I"], float) / L,
                   np.asarray(per["L_O"], float) / L, int(n_dir))

    def bounds(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(L_I, L_O) at the angles ``theta`` (NaN where the zone has no data)."""
        full_lo = np.full(self.n_dir, np.nan)
        full_hi = np.full(self.n_dir, np.nan)
        k = _window_index(self.angles, self.n_dir)
        full_lo[k], full_hi[k] = self.L_I, self.L_O
        j = _window_index(np.asarray(theta, float), self.n_dir)
        return full_lo[j], full_hi[j]

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Whether the points (x, y) lie in the zone."""
        dx, dy = np.asarray(x) - self.center[0], np.asarray(y) - self.center[1]
        r = np.hypot(dx, dy)
        lo, hi = self.bounds(np.arctan2(dy, dx))
        with np.errstate(invalid="ignore"):
            return (r > lo) & (r < hi)

    def windows(self, n: int = N_WINDOWS) -> tuple[np.ndarray, np.ndarray]:
        """(L_I, L_O) averaged over the zone's directions in each of ``n`` windows (NaN
        for windows without data)."""
        j = _window_index(self.angles, n)
        lo, hi = np.full(n, np.nan), np.full(n, np.nan)
        for w in range(n):
            sel = j == w
            if sel.any():
                lo[w], hi[w] = float(np.mean(self.L_I[sel])), float(np.mean(self.L_O[sel]))
        return lo, hi

    @property
    def mean_extent(self) -> tuple[float, float]:
        return float(np.mean(self.L_I)), float(np.mean(self.L_O))


def _polar(X: np.ndarray, center: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    dx, dy = X[0] - center[0], X[1] - center[1]
    return np.hypot(dx, dy), np.arctan2(dy, dx)


def hoop_stress(q: dict, center: Sequence[float]) -> np.ndarray:
    """σ_θθ = e_θ·N·e_θ about ``center`` at the quadrature points."""
    X, N = np.asarray(q["x"]), np.asarray(q["N"])
    r, th = _polar(X, center)
    c, s = np.cos(th), np.sin(th)
    return s * s * N[0, 0] - 2 * c * s * N[0, 1] + c * c * N[1, 1]


def hoop_in_zone(q: dict, zone: PolarZone, R: float, exclude: float,
                 scale: float) -> dict[str, Any] | None:
    """Mean and rms of σ_θθ / ``scale`` over the quadrature points in ``zone`` outside
    the band |r − R| < ``exclude`` (the bending layer); None if the zone is empty."""
    X = np.asarray(q["x"])
    r, _ = _polar(X, zone.center)
    sel = zone.contains(X[0], X[1]) & (np.abs(r - R) >= exclude)
    if sel.sum() < 10:
        return None
    s = hoop_stress(q, zone.center)[sel] / scale
    a = np.asarray(q["dx"])[sel]
    mean = float(np.sum(s * a) / np.sum(a))
    return {"mean_over_S": mean, "rms_over_S": float(np.sqrt(np.sum(s * s * a) / np.sum(a))),
            "area": float(np.sum(a)),
            "definition": "area-weighted mean of sigma_tt (about the drop centre) / S over "
                          "the quadrature points inside the 2D tension-field wrinkled zone "
                          "of this drop, the contact line's bending layer |r - R| < 6 l* "
                          "left out; tension-field theory: 0"}


def _interval(r: np.ndarray, v: np.ndarray, anchor: float) -> tuple[float, float]:
    """The interval around ``anchor`` where v < 0 (NaN if v >= 0 near it): crossings by
    linear interpolation, the grid's ends where it reaches them."""
    ok = np.isfinite(v)
    r, v = r[ok], v[ok]
    if r.size < 3:
        return math.nan, math.nan
    neg = v < 0
    if not neg.any():
        return math.nan, math.nan
    i = int(np.argmin(np.abs(r - anchor)))
    if not neg[i]:
        cand = np.nonzero(neg)[0]
        i = int(cand[np.argmin(np.abs(r[cand] - anchor))])
    i0, i1 = i, i
    while i0 > 0 and neg[i0 - 1]:
        i0 -= 1
    while i1 < r.size - 1 and neg[i1 + 1]:
        i1 += 1

    def cross(a: int, b: int) -> float:
        return float(r[a] - v[a] * (r[b] - r[a]) / (v[b] - v[a]))
    lo = cross(i0 - 1, i0) if i0 > 0 else float(r[0])
    hi = cross(i1, i1 + 1) if i1 < r.size - 1 else float(r[-1])
    return lo, hi


def _window_profiles(q: dict, center: Sequence[float], r_edges: np.ndarray, n: int,
                     elements: np.ndarray | None) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per window, (area-weighted mean r, area-weighted mean σ_θθ) in the radial bins
    ``r_edges`` (NaN in empty bins)."""
    X = np.asarray(q["x"])
    s = hoop_stress(q, center)
    a = np.asarray(q["dx"])
    if elements is not None:
        X, s, a = X[:, elements], s[elements], a[elements]
    r, th = _polar(X, center)
    r, th, s, a = r.ravel(), th.ravel(), s.ravel(), a.ravel()
    w = _window_index(th, n)
    b = np.digitize(r, r_edges) - 1
    nb = r_edges.size - 1
    ok = (b >= 0) & (b < nb)
    out = []
    for j in range(n):
        sel = ok & (w == j)
        den = np.bincount(b[sel], weights=a[sel], minlength=nb)
        num = np.bincount(b[sel], weights=(s * a)[sel], minlength=nb)
        rr = np.bincount(b[sel], weights=(r * a)[sel], minlength=nb)
        with np.errstate(invalid="ignore", divide="ignore"):
            out.append((np.where(den > 0, rr / den, np.nan), np.where(den > 0, num / den, np.nan)))
    return out


def stress_extent_windows(q: dict, center: Sequence[float], R: float, r_edges: np.ndarray,
                          *, exclude: float = 0.0, n: int = N_WINDOWS,
                          elements: np.ndarray | None = None
                          ) -> tuple[np.ndarray, np.ndarray]:
    """Per window, (L_I, L_O): the compressive interval of the bin-averaged σ_θθ about
    ``center`` around the contact line r = R (``exclude``: bins whose centre lies within
    it of R are dropped, the bending layer's kink); ``elements`` restricts the points
    (e.g. to exclude other drops' wet discs)."""
    mids = 0.5 * (r_edges[1:] + r_edges[:-1])
    keep = np.abs(mids - R) >= exclude
    lo, hi = np.full(n, np.nan), np.full(n, np.nan)
    for j, (rm, prof) in enumerate(_window_profiles(q, center, r_edges, n, elements)):
        m = keep & np.isfinite(prof)
        lo[j], hi[j] = _interval(rm[m], prof[m], R)
    return lo, hi


@dataclass(frozen=True)
class DiscObstacle:
    """An obstacle for :func:`window_room`: the disc |x − center| < radius (another
    drop's wet disc, an annulus' hole)."""

    center: tuple[float, float]
    radius: float

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.hypot(np.asarray(x) - self.center[0], np.asarray(y) - self.center[1]) \
            < self.radius


def window_room(center: Sequence[float], outer_radius: float,
                others: Sequence["PolarZone | DiscObstacle"] = (), *, n: int = N_WINDOWS,
                step: float = 0.01) -> np.ndarray:
    """Per window, the room ρ: the shortest distance from ``center`` along the window's
    two edge rays and its centre ray to the sheet's edge |x| = ``outer_radius`` or into
    one of the ``others`` (other drops' zones or discs, a hole; sampled every ``step``;
    three rays per window, so on a curved edge ρ can exceed the least distance over the
    window by ~1 %)."""
    c = np.asarray(center, float)
    room = np.full(n, np.inf)
    for j in range(n):
        for th in 2.0 * np.pi * np.array([j, j + 0.5, j + 1.0]) / n:
            e = np.array([math.cos(th), math.sin(th)])
            p = float(c @ e)
            rho = -p + math.sqrt(max(p * p - float(c @ c) + outer_radius**2, 0.0))
            t = np.arange(step, rho, step)
            pts = c[:, None] + e[:, None] * t
            for z in others:
                inside = np.nonzero(z.contains(pts[0], pts[1]))[0]
                if inside.size:
                    rho = min(rho, float(t[inside[0]]))
            room[j] = min(room[j], rho)
    return room


def outer_field_extent_windows(q: dict, center: Sequence[float], r_edges: np.ndarray,
                               L_ref: np.ndarray, room: np.ndarray, *, n: int = N_WINDOWS,
                               elements: np.ndarray | None = None, min_bins: int = 6
                               ) -> tuple[np.ndarray, np.ndarray]:
    """Per window, (L, relative rms misfit): σ_θθ = A − B/r² least-squares fitted to the
    window's bin-averaged hoop stress on r ∈ [(L_ref + ρ)/2, 0.98 ρ] and L = (B/A)^{1/2}
    (module docstring). NaN where the band is empty (ρ ≤ L_ref), has fewer than
    ``min_bins`` bins, or the fit has no zero (A ≤ 0 or B ≤ 0)."""
    L, misfit = np.full(n, np.nan), np.full(n, np.nan)
    for j, (rm, prof) in enumerate(_window_profiles(q, center, r_edges, n, elements)):
        if not (np.isfinite(L_ref[j]) and np.isfinite(room[j]) and room[j] > L_ref[j]):
            continue
        lo, hi = 0.5 * (L_ref[j] + room[j]), 0.98 * room[j]
        sel = np.isfinite(prof) & (rm >= lo) & (rm <= hi)
        if sel.sum() < min_bins:
            continue
        M = np.c_[np.ones(int(sel.sum())), -1.0 / rm[sel] ** 2]
        (A, B), *_ = np.linalg.lstsq(M, prof[sel], rcond=None)
        res = M @ [A, B] - prof[sel]
        misfit[j] = float(np.sqrt(np.mean(res**2) / max(np.mean(prof[sel] ** 2), 1e-300)))
        if A > 0.0 and B > 0.0:
            L[j] = float(np.sqrt(B / A))
    return L, misfit


def amplitude_extent_windows(wfun: Callable[[np.ndarray], np.ndarray],
                             center: Sequence[float], radii: np.ndarray, *,
                             n: int = N_WINDOWS, n_theta: int = 48, fraction: float = 0.1
                             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per window, (L_I, L_O, peak amplitude) of the wrinkle amplitude a(r) (module
    docstring); ``wfun(points (2, m)) -> w`` must accept every grid point (radii inside
    the sheet). NaN where the window has no amplitude above 1e-12 x max |w|."""
    c = np.asarray(center, float)
    edges = 2.0 * np.pi * np.arange(n + 1) / n
    lo, hi, peak = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
    t = (np.arange(n_theta) + 0.5) / n_theta
    amps = []
    for j in range(n):
        th = edges[j] + t * (edges[j + 1] - edges[j])
        R_, T_ = np.meshgrid(radii, th, indexing="ij")
        pts = np.vstack([c[0] + (R_ * np.cos(T_)).ravel(), c[1] + (R_ * np.sin(T_)).ravel()])
        w = np.asarray(wfun(pts)).reshape(R_.shape)
        A = np.vstack([np.ones_like(t), t - 0.5]).T
        coef, *_ = np.linalg.lstsq(A, w.T, rcond=None)
        res = w - (A @ coef).T
        amps.append((np.sqrt(np.mean(res * res, axis=1)), float(np.max(np.abs(w)))))
    for j, (a, wmax) in enumerate(amps):
        if not a.max() > 1e-12 * max(wmax, 1e-300):
            continue
        i = int(np.argmax(a))
        on = a >= fraction * a[i]
        i0, i1 = i, i
        while i0 > 0 and on[i0 - 1]:
            i0 -= 1
        while i1 < a.size - 1 and on[i1 + 1]:
            i1 += 1
        lo[j], hi[j], peak[j] = float(radii[i0]), float(radii[i1]), float(a[i])
    return lo, hi, peak
