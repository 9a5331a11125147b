"""Which wrinkle numbers can a drop hold? States with N + s wrinkles made from one with N.

A drop without cyclic symmetry (off-centre, or one of several) has no sector scan
(:mod:`fvkfem.studies.scan`) to tell which wrinkle number N its energy prefers, and its
continuation path ends on whichever N its mode changes left it on. Here the other
numbers are reached from the path's own end state x (N wrinkles) instead:

1. sample w on circles r_i about the drop's centre (the analysis's sampling annulus) and
   take the azimuthal Fourier coefficients c_k(r_i);
2. move every wrinkle harmonic k >= k_min to k + s, with the gain k / (k + s), so that
   the excess length A² k² of each harmonic is kept (A ∝ 1/k at a fixed strain slack):

       δw(r, θ) = taper(r) Re Σ_{k >= k_min} [ (k/(k+s)) c_k e^{i(k+s)θ} − c_k e^{ikθ} ],

   the harmonics below k_min (the mean and the off-centre asymmetry) untouched;
3. project δw (bilinear in (r, θ) between the circles, zero outside the annulus) on the
   plate element's space by L² projection and add it to w; u is kept (with relations
   between DOFs, as Argyris's, the slave DOFs then follow the masters: the state stays
   admissible, the projection is then not exactly the L² one);
4. descend the energy from there (:func:`fvkfem.numerics.descent.descend`, the path's
   own descent, which stops only on a stable equilibrium: K positive definite).

The end states' wrinkle numbers and energies then say which N are stable at this
bendability (a band) and which has the least energy. ``s = 0`` relaxes x itself: the
control that the end state of the path was a minimum already.
"""

from __future__ import annotations

import time
from typing import Any, Sequence

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from fvkfem.errors import InputError, NumericalError
from fvkfem.numerics.descent import descend

from .measure import wrinkle_measure
from .sampling import state_sampler


def shift_harmonics(W: np.ndarray, shift: int, k_min: int) -> np.ndarray:
    """δW on a polar grid: W (n_r, n_theta) sampled at θ_j = 2π j / n_theta, every
    harmonic k >= k_min moved to k + shift with gain k / (k + shift) (module docstring,
    step 2); returns the increment (n_r, n_theta)."""
    W = np.asarray(W, float)
    n = W.shape[1]
    kmax = n // 2
    if not 1 <= k_min <= kmax:
        raise ValueError(f"k_min = {k_min} outside 1 .. {kmax} (n_theta = {n})")
    if k_min + shift < 1:
        raise ValueError(f"shift {shift} moves harmonic k_min = {k_min} to {k_min + shift} "
                         "(< 1): raise k_min")
    C = np.fft.rfft(W, axis=1)
    D = np.zeros_like(C)
    # sources and targets strictly below Nyquist (irfft halves a Nyquist bin and drops
    # its sine part); the harmonics a positive shift would push there are removed
    top = kmax if n % 2 else kmax - 1
    k = np.arange(k_min, top + 1 - max(shift, 0))
    D[:, k + shift] += C[:, k] * (k / (k + shift))
    D[:, k_min:top + 1] -= C[:, k_min:top + 1]
    return np.fft.irfft(D, n=n, axis=1)


def taper(r: np.ndarray, r_lo: float, r_hi: float, frac: float = 0.1) -> np.ndarray:
    """1 inside [r_lo, r_hi] but for cosine ramps over ``frac`` of the span at both ends,
    0 at r_lo and r_hi: the increment fades into the unchanged sheet."""
    r = np.asarray(r, float)
    if not r_hi > r_lo:
        raise ValueError(f"taper: empty annulus {r_lo} .. {r_hi}")
    w = frac * (r_hi - r_lo)
    t = np.clip(np.minimum(r - r_lo, r_hi - r) / w, 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * t)


def _check_problem(problem: Any) -> None:
    if getattr(problem, "saddle_point", False) or getattr(problem, "Ns", 0):
        raise InputError("a state of another wrinkle number needs a w-only element (Morley, "
                         "Argyris): HHJ's moments would not follow the new w",
                         path="discretization.element", value="hhj",
                         allowed="morley | argyris")
    if getattr(problem, "periodic", None) is not None:
        raise InputError("a cyclic sector holds only multiples of its own wavenumber: "
                         "another wrinkle number needs the full sheet",
                         path="discretization.sector", value=problem.periodic.angle,
                         allowed="none")


def shifted_state(problem: Any, x: np.ndarray, center: Sequence[float], r_lo: float,
                  r_hi: float, shift: int, *, k_min: int, n_r: int = 160,
                  n_theta: int = 512) -> np.ndarray:
    """The state x with its wrinkle harmonics about ``center`` moved by ``shift`` on the
    annulus r_lo <= r <= r_hi (module docstring, steps 1-3). Needs a plate element whose
    w-space has an L² projection (Morley, Argyris); an HHJ state's moments would not
    follow w."""
    _check_problem(problem)
    cx, cy = (float(c) for c in center)
    r = np.linspace(r_lo, r_hi, n_r)
    th = 2 * np.pi * np.arange(n_theta) / n_theta
    R, TH = np.meshgrid(r, th, indexing="ij")
    pts = np.vstack([cx + (R * np.cos(TH)).ravel(), cy + (R * np.sin(TH)).ravel()])
    W = state_sampler(problem, x)(pts).reshape(n_r, n_theta)
    dW = shift_harmonics(W, shift, k_min) * taper(r, r_lo, r_hi)[:, None]
    grid = RegularGridInterpolator((r, np.append(th, 2 * np.pi)),
                                   np.hstack([dW, dW[:, :1]]), bounds_error=False,
                                   fill_value=0.0)

    def dw_at(X: np.ndarray) -> np.ndarray:
        dx, dy = X[0] - cx, X[1] - cy
        q = np.stack([np.hypot(dx, dy), np.mod(np.arctan2(dy, dx), 2 * np.pi)], axis=-1)
        return grid(q.reshape(-1, 2)).reshape(X.shape[1:])

    dw = np.asarray(problem.basis_w.project(dw_at))
    y = problem.expand(x)
    y[problem.Nu:problem.Nu + problem.Nw] += dw
    return problem.restrict(y)


def wrinkle_band(problem: Any, x: np.ndarray, ctx: Any, center: Sequence[float],
                 radii: np.ndarray, shifts: Sequence[int], *, k_min: int | None = None,
                 max_iter: int = 200, log=print) -> list[dict[str, Any]]:
    """For each shift s: the state of N + s wrinkles relaxed to a minimum (module
    docstring). Rows: shift, seeded N, end N and amplitude, energy, converged, descent
    iterations, inertia, seconds (failures are rows too, with their reason)."""
    _check_problem(problem)
    radii = np.asarray(radii, float)
    measure = wrinkle_measure(problem, center, radii)
    N0, _ = measure(x)
    if N0 is None:
        raise NumericalError("wrinkle_band: the state has no wrinkle pattern on the circles")
    km = k_min if k_min is not None else max(3, N0 // 2)
    rows = []
    for s in shifts:
        t0 = time.perf_counter()
        row: dict[str, Any] = {"shift": int(s), "seeded N": N0 + int(s)}
        try:
            xs = shifted_state(problem, x, center, float(radii[0]), float(radii[-1]), int(s),
                               k_min=km)
            row["seed N"], row["seed amplitude"] = measure(xs)
            row["seed energy"] = problem.energy(xs)
            res = descend(problem, xs, ctx, max_iter=max_iter)
            xe = res.x
            row.update(converged=True, iterations=res.iterations, inertia=res.inertia,
                       residual=res.residual_norm)
        except (NumericalError, ValueError) as exc:   # a seed that fails is a row too
            xe = exc.details.get("x") if isinstance(exc, NumericalError) else None
            row.update(converged=False, reason=f"{type(exc).__name__}: {exc}",
                       iterations=getattr(exc, "iterations", None))
        if xe is not None:
            row["N"], row["amplitude"] = measure(xe)
            row["energy"] = problem.energy(xe)
            row["x"] = xe
        row["seconds"] = time.perf_counter() - t0
        log(f"shift {s:+d}: seeded N = {row['seeded N']} (measured {row.get('seed N')}), "
            f"end N = {row.get('N')}, E = {row.get('energy')!r}, converged "
            f"{row['converged']} in {row['iterations']} iterations, {row['seconds']:.0f} s")
        rows.append(row)
    return rows

