"""How finely a mesh resolves the wrinkles on it, and the amplitude error that implies.

* :func:`elements_per_wavelength` — n = λ(r) / h_e, the wavelength λ(r) = 2π r / N of N
  wrinkles at the element's distance r from the drop's centre over the element's mean
  edge length h_e, the area-weighted median over the triangles whose centroid lies in
  the wrinkled zone L_I <= r <= L_O (by area, so that the fine band along a contact line
  inside the zone does not count for the zone): what the mesh gives, whatever its sizes
  were asked to be;
* :func:`amplitude_error` — the amplitude's relative discretisation error expected at
  that n, from the law measured per element (:data:`AMPLITUDE_LAW`):

      A(n) / A(∞) − 1 ≈ e10 (n / 10)^-p

  measured by a series of one scene on meshes that differ in the wrinkle zone only,
  A(∞) from the fit A(n) = A(∞) + C n^-p (``validation/benchmarks/wrinkle_resolution.md``).
  An element without a measured law gets None: not measured, no estimate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class AmplitudeLaw:
    """A(n)/A(∞) − 1 ≈ e10 (n/10)^-p, measured on ``scene`` over n in ``n_range``."""

    e10: float
    p: float
    n_range: tuple[float, float]
    scene: str
    source: str = "validation/benchmarks/wrinkle_resolution.md"

    def at(self, n: float) -> float:
        return self.e10 * (n / 10.0) ** -self.p


#: per element; n is :func:`elements_per_wavelength` of the series' meshes
AMPLITUDE_LAW: dict[str, AmplitudeLaw] = {
    # fitted over mesh n = 12.2 .. 64 (A(inf) = 1.3950 um; the law is within 2e-4 of
    # every point there); at n = 4.9 .. 8.4 the error is 15-20 %, below the law
    "morley": AmplitudeLaw(e10=0.128, p=1.67, n_range=(12.0, 64.0),
                           scene="the quickstart's sector (eps^-1 = 995, N = 23), "
                                 "2026-12-18"),
    # fitted over mesh n = 5.2 .. 15.2 (A(inf) = 1.6648 um, p = 3.24; residuals <= 1e-5
    # relative; the fit through the three coarser meshes had predicted the finest one
    # to 6e-5); from below: the amplitude grows with n
    "argyris": AmplitudeLaw(e10=-9.35e-4, p=3.24, n_range=(5.0, 16.0),
                            scene="the quickstart drop on the full disc, seeded (eps^-1 = "
                                  "995, N = 21), 2026-12-18",
                            source="validation/benchmarks/wrinkle_resolution_full_disc.md"),
}


def elements_per_wavelength(p: np.ndarray, t: np.ndarray, center: Sequence[float],
                            L_I: float, L_O: float, N: float) -> float | None:
    """Area-weighted median over the triangles (vertices ``p`` (2, nv), triangles ``t``
    (3, ne)) with centroid in L_I <= |x − center| <= L_O of (2π r / N) / (mean edge
    length); None when no triangle lies there (lengths in one unit)."""
    if not (N and L_O > L_I > 0):
        return None
    P = p[:, t]                                               # (2, 3, ne)
    c = P.mean(axis=1)
    r = np.hypot(c[0] - center[0], c[1] - center[1])
    sel = (r >= L_I) & (r <= L_O)
    if not sel.any():
        return None
    P = P[:, :, sel]
    h = (np.linalg.norm(P[:, 0] - P[:, 1], axis=0) + np.linalg.norm(P[:, 1] - P[:, 2], axis=0)
         + np.linalg.norm(P[:, 2] - P[:, 0], axis=0)) / 3.0
    area = 0.5 * np.abs((P[0, 1] - P[0, 0]) * (P[1, 2] - P[1, 0])
                        - (P[0, 2] - P[0, 0]) * (P[1, 1] - P[1, 0]))
    n = 2.0 * math.pi * r[sel] / N / h
    order = np.argsort(n)
    cum = np.cumsum(area[order])
    return float(n[order][np.searchsorted(cum, 0.5 * cum[-1])])


def amplitude_error(element: str, n: float | None) -> dict | None:
    """The expected relative amplitude error at n elements per wavelength and where the
    law comes from (None: no law measured for ``element``, or no n)."""
    law = AMPLITUDE_LAW.get(element)
    if law is None or n is None:
        return None
    lo, hi = law.n_range
    return {"relative": law.at(n), "law": f"{law.e10:g} (n/10)^-{law.p:g}",
            "inside_measured_range": bool(lo <= n <= hi), "scene": law.scene,
            "source": law.source}
