"""Extent of the tension-field zone read from the stresses of a wrinkled state.

Tension-field theory (TFT) splits an axisymmetric sheet into a wrinkled zone, where the
angle-averaged hoop stress vanishes, and a taut zone carrying the Lamé plane-stress field

    σ_rr = A + B/r²,   σ_θθ = A − B/r²,

whose hoop stress is zero at the edge of the wrinkled zone: L = (B/A)^{1/2}. At finite
bendability the jump at L is smoothed over a boundary layer whose width shrinks as ε → 0,
so two stress-based readings are kept:

* ``crossing``: the outermost radius where the angle-averaged ⟨σ_θθ⟩ turns from
  compressive (or zero) to tensile (inside the boundary layer; converges slowly);
* ``lame_fit``: the outer-solution reading: the Lamé field fitted (least squares, σ_rr
  and σ_θθ together, every bin with equal weight) to the taut outer half
  r ∈ [(r_c + R_out)/2, 0.98 R_out], r_c the crossing, and L = (B/A)^{1/2}. The relative
  rms misfit of the fit is reported: it is small only where the outer field really is
  Lamé, which TFT predicts.

Pure numpy on binned profiles (:mod:`fvkfem.analysis.profiles`); lengths in the profile's
units.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

CRITERION = ("L = (B/A)^(1/2), the hoop-stress zero of the Lame field sigma_rr = A + B/r^2, "
             "sigma_tt = A - B/r^2 fitted to the angle-averaged stresses over the taut outer "
             "half r in [(r_c + R_out)/2, 0.98 R_out], r_c = outermost radius where "
             "<sigma_tt> turns tensile")


@dataclass(frozen=True)
class StressExtent:
    """Stress-based extent of the wrinkled zone (``None`` fields: not measurable)."""

    lame_fit: float | None
    crossing: float | None
    fit_range: tuple[float, float] | None
    misfit: float | None          # rms(σ_fit − σ)/rms(σ) over the fit range
    criterion: str = CRITERION
    note: str | None = None

    def to_dict(self) -> dict:
        return asdict(self)


def hoop_crossing(r: np.ndarray, s_tt: np.ndarray) -> float | None:
    """Outermost radius where ``s_tt`` turns from ≤ 0 to > 0 (linear interpolation)."""
    r, s = np.asarray(r, float), np.asarray(s_tt, float)
    i = np.flatnonzero((s[:-1] <= 0.0) & (s[1:] > 0.0))
    if i.size == 0:
        return None
    k = int(i[-1])
    return float(r[k] - s[k] * (r[k + 1] - r[k]) / (s[k + 1] - s[k]))


def lame_fit(r: np.ndarray, s_rr: np.ndarray, s_tt: np.ndarray) -> tuple[float, float, float]:
    """Least-squares (A, B, relative rms misfit) of σ_rr = A + B/r², σ_θθ = A − B/r²."""
    r = np.asarray(r, float)
    q = 1.0 / r**2
    M = np.vstack([np.c_[np.ones_like(r), q], np.c_[np.ones_like(r), -q]])
    rhs = np.r_[np.asarray(s_rr, float), np.asarray(s_tt, float)]
    (A, B), *_ = np.linalg.lstsq(M, rhs, rcond=None)
    misfit = float(np.sqrt(np.mean((M @ [A, B] - rhs) ** 2) / max(np.mean(rhs**2), 1e-300)))
    return float(A), float(B), misfit


def stress_extent(r: np.ndarray, s_rr: np.ndarray, s_tt: np.ndarray, R_out: float, *,
                  min_bins: int = 6) -> StressExtent:
    """Extent of the wrinkled zone from binned angle-averaged stresses (see module doc)."""
    r = np.asarray(r, float)
    s_rr, s_tt = np.asarray(s_rr, float), np.asarray(s_tt, float)
    ok = np.isfinite(r) & np.isfinite(s_rr) & np.isfinite(s_tt)
    r, s_rr, s_tt = r[ok], s_rr[ok], s_tt[ok]
    r_c = hoop_crossing(r, s_tt)
    if r_c is None:
        note = ("hoop stress nowhere compressive: no wrinkled zone" if np.all(s_tt > 0)
                else "hoop stress does not turn tensile inside the sheet")
        return StressExtent(None, None, None, None, note=note)
    lo, hi = 0.5 * (r_c + R_out), 0.98 * R_out
    sel = (r >= lo) & (r <= hi)
    if sel.sum() < min_bins:
        return StressExtent(None, r_c, (lo, hi), None,
                            note=f"only {int(sel.sum())} bins in the taut outer half")
    A, B, misfit = lame_fit(r[sel], s_rr[sel], s_tt[sel])
    if A <= 0.0 or B <= 0.0:
        return StressExtent(None, r_c, (lo, hi), misfit,
                            note=f"fitted Lame field has no hoop-stress zero (A={A:.3g}, B={B:.3g})")
    return StressExtent(float(np.sqrt(B / A)), r_c, (lo, hi), misfit)
