"""Wrinkle analysis: azimuthal Fourier modes of the deflection on circles.

Given a sampler ``w(points) -> values`` of the deflection, on circles of radius r about a
drop centre c the deflection is expanded as

    w(r, θ) = a_0(r) + Σ_{m≥1} [a_m(r) cos mθ + b_m(r) sin mθ],

and the mode amplitude is A_m(r) = (a_m² + b_m²)^{1/2} (the peak height of that mode).

* Wrinkle number N: the dominant m ≥ ``m_min`` of the radially summed power
  Σ_r A_m(r)² over the analysed radii (bands near contact lines excluded on request,
  where the axisymmetric bending kink dominates).
* Amplitude profile A(r) = A_N(r); the rms of all non-axisymmetric modes is also kept.
* Extent L_I, L_O: the contiguous radial interval around the amplitude peak where
  A_N(r) >= ``extent_fraction`` x max A_N (criterion stated in the result).

Pure numpy: no FEM here; the sampler hides the discretisation.
"""

from __future__ import annotations

from dataclasses import dataclass, asdict
from typing import Callable, Sequence

import numpy as np

Sampler = Callable[[np.ndarray], np.ndarray]  # points (2, n) -> values (n,) or (k, n)


@dataclass(frozen=True)
class AzimuthalSpectrum:
    """Mode amplitudes A[i, m] at radii r[i] (m = 0 .. n_theta/2)."""

    r: np.ndarray
    amplitudes: np.ndarray  # (n_r, n_modes); column 0 = |mean|
    mean: np.ndarray  # a_0(r): the axisymmetric part

    @property
    def modes(self) -> np.ndarray:
        return np.arange(self.amplitudes.shape[1])


@dataclass(frozen=True)
class WrinkleResult:
    """Measured wrinkle pattern (lengths in the sampler's units)."""

    number: int
    amplitude: float  # max_r A_N(r)
    L_I: float
    L_O: float
    r: np.ndarray
    amplitude_profile: np.ndarray  # A_N(r)
    rms_profile: np.ndarray  # (Σ_{m≥1} A_m²/2)^{1/2}
    dominance: float  # power share of mode N among m >= m_min
    second_number: int  # runner-up mode
    criterion: str

    def to_dict(self) -> dict:
        d = asdict(self)
        for k in ("r", "amplitude_profile", "rms_profile"):
            d[k] = np.asarray(d[k]).tolist()
        return d


def circle_points(center: Sequence[float], r: float, n_theta: int) -> np.ndarray:
    """Points (2, n_theta) on the circle |x − c| = r at θ_j = 2πj/n_theta."""
    th = 2.0 * np.pi * np.arange(n_theta) / n_theta
    return np.vstack([center[0] + r * np.cos(th), center[1] + r * np.sin(th)])


def azimuthal_spectrum(sample: Sampler, center: Sequence[float], radii: np.ndarray,
                       n_theta: int = 512) -> AzimuthalSpectrum:
    """FFT of ``sample`` on each circle: A_m(r) = 2|ŵ_m|/n (m ≥ 1), |ŵ_0|/n (m = 0)."""
    radii = np.asarray(radii, dtype=float)
    pts = np.hstack([circle_points(center, r, n_theta) for r in radii])
    vals = np.asarray(sample(pts), dtype=float).reshape(len(radii), n_theta)
    if not np.all(np.isfinite(vals)):
        raise ValueError("non-finite deflection values on the analysis circles")
    spec = np.fft.rfft(vals, axis=1) / n_theta
    amp = 2.0 * np.abs(spec)
    amp[:, 0] = np.abs(spec[:, 0])
    if n_theta % 2 == 0:
        amp[:, -1] = np.abs(spec[:, -1])
    return AzimuthalSpectrum(r=radii, amplitudes=amp, mean=spec[:, 0].real)


def _contiguous_extent(r: np.ndarray, a: np.ndarray, frac: float) -> tuple[float, float]:
    """Interval around argmax(a) where a >= frac·max(a), edges linearly interpolated."""
    i0 = int(np.argmax(a))
    thr = frac * a[i0]
    lo = i0
    while lo > 0 and a[lo - 1] >= thr:
        lo -= 1
    hi = i0
    while hi < len(a) - 1 and a[hi + 1] >= thr:
        hi += 1

    def cross(i: int, j: int) -> float:  # between i (below) and j (above threshold)
        if a[j] == a[i]:
            return float(r[j])
        t = (thr - a[i]) / (a[j] - a[i])
        return float(r[i] + t * (r[j] - r[i]))

    L_I = cross(lo - 1, lo) if lo > 0 else float(r[0])
    L_O = cross(hi + 1, hi) if hi < len(a) - 1 else float(r[-1])
    return L_I, L_O


def analyse_wrinkles(spectrum: AzimuthalSpectrum, *, m_min: int = 2,
                     exclude: Sequence[tuple[float, float]] = (),
                     extent_fraction: float = 0.1,
                     min_amplitude: float = 0.0) -> WrinkleResult | None:
    """Wrinkle number, amplitude profile and extent from an azimuthal spectrum.

    ``exclude`` lists radial bands (r_lo, r_hi) left out of the choice of N (e.g. the
    bending boundary layer at a contact line). Returns None when the largest
    non-axisymmetric amplitude is <= ``min_amplitude`` (no wrinkles).
    m = 1 (a tilt) is excluded by ``m_min = 2``.
    """
    r, amp = spectrum.r, spectrum.amplitudes
    keep = np.ones(len(r), bool)
    for lo, hi in exclude:
        keep &= ~((r >= lo) & (r <= hi))
    if not keep.any():
        raise ValueError("every analysis radius is excluded")
    power = (amp[keep, m_min:] ** 2).sum(axis=0)
    if power.size == 0 or power.max() <= 0.0:
        return None
    order = np.argsort(power)[::-1]
    N = int(order[0] + m_min)
    second = int(order[1] + m_min) if len(order) > 1 else N
    a_N = amp[:, N]
    if a_N.max() <= min_amplitude:
        return None
    rms = np.sqrt(0.5 * (amp[:, 1:] ** 2).sum(axis=1))
    L_I, L_O = _contiguous_extent(r, np.where(keep, a_N, np.interp(r, r[keep], a_N[keep])),
                                  extent_fraction)
    return WrinkleResult(
        number=N,
        amplitude=float(a_N.max()),
        L_I=L_I,
        L_O=L_O,
        r=r,
        amplitude_profile=a_N,
        rms_profile=rms,
        dominance=float(power[N - m_min] / power.sum()),
        second_number=second,
        criterion=(f"dominant azimuthal mode m>={m_min} of sum_r A_m(r)^2; extent where "
                   f"A_N(r) >= {extent_fraction:g} max A_N, contiguous around the peak"),
    )


def polar_stress_average(sample_stress: Sampler, center: Sequence[float], radii: np.ndarray,
                         n_theta: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """Angle-averaged σ_rr(r), σ_θθ(r) from a sampler of (N_xx, N_xy, N_yy) (shape (3, n)).

    σ_rr = e_r·N·e_r, σ_θθ = e_θ·N·e_θ, averaged over θ on each circle.
    """
    radii = np.asarray(radii, dtype=float)
    th = 2.0 * np.pi * np.arange(n_theta) / n_theta
    pts = np.hstack([circle_points(center, r, n_theta) for r in radii])
    nxx, nxy, nyy = np.asarray(sample_stress(pts), dtype=float)
    c = np.tile(np.cos(th), len(radii))
    s = np.tile(np.sin(th), len(radii))
    srr = c * c * nxx + 2 * c * s * nxy + s * s * nyy
    stt = s * s * nxx - 2 * c * s * nxy + c * c * nyy
    return (srr.reshape(len(radii), n_theta).mean(axis=1),
            stt.reshape(len(radii), n_theta).mean(axis=1))


def one_sided_limit(r: np.ndarray, f: np.ndarray, r0: float, side: str) -> float:
    """Linear extrapolation of f to r0 from the two sample radii nearest r0 on one side."""
    mask = r < r0 if side == "inside" else r > r0
    if mask.sum() < 2:
        raise ValueError(f"need two samples {side} r = {r0}")
    rr, ff = r[mask], f[mask]
    idx = np.argsort(np.abs(rr - r0))[:2]
    (r1, r2), (f1, f2) = rr[idx], ff[idx]
    return float(f1 + (r0 - r1) * (f2 - f1) / (r2 - r1))
