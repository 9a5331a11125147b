"""Measuring a discretised state on circles about a drop: the one sampling rule, mode
labels and wrinkle numbers (what the path drivers of :mod:`fvkfem.numerics` are given).

* :func:`sampling_annulus` — the radii on which a drop's (or an annulus's) wrinkles are
  analysed: from half the predicted inner extent to 1.25 times the outer one, inside the
  sheet and short of the other drops; the same rule for the wrinkle analysis of the
  final state, the wrinkle number tracked along a path and the labels of eigenvectors;
* :func:`mode_classifier` — ``v -> (m, purity)``: the dominant azimuthal wavenumber of the
  w-part of a DOF vector on those circles and its share of the power;
* :func:`wrinkle_measure` — ``x -> (N, amplitude)`` of a state (None, None if flat);
* :func:`labelled_stability` — the lowest modes of a state, labelled on circles.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Sequence

import numpy as np

from fvkfem.numerics.stability import problem_stability

from .sampling import state_sampler
from .wrinkles import analyse_wrinkles, azimuthal_spectrum


def sampling_annulus(scene: Any, L_I: float | None, L_O: float | None,
                     index: int = 0) -> tuple[float, float]:
    """(r_lo, r_hi) about drop ``index`` (the sheet's centre without drops), problem units.

    r_lo = max(R_in + 0.02, L_I / 2) (L_I default 0.5), r_hi = min(1.25 L_O, 0.97 room)
    (L_O default 0.8 room), with room the distance from the centre to the sheet edge and,
    with several drops, to the nearest other contact line.
    """
    center = scene.drop_center(index)
    r_in = scene.inner_radius_nd or 0.0
    room = scene.outer_radius_nd - math.hypot(*center)
    for j, d in enumerate(scene.drops_nd):
        if j != index:
            room = min(room, math.dist(center, d.center) - d.radius)
    r_lo = max(r_in + 0.02, 0.5 * (L_I or 0.5))
    r_hi = min(1.25 * (L_O or 0.8 * room), 0.97 * room)
    return r_lo, r_hi


def mode_wavenumber(problem: Any, v: np.ndarray, center: Sequence[float],
                    radii: Sequence[float], n_theta: int = 512) -> tuple[int, float]:
    """Dominant azimuthal wavenumber of the w-part of a DOF vector and its power share
    (-1, 0 if a labelling circle leaves the sheet)."""
    fv, f0 = state_sampler(problem, v), state_sampler(problem, 0 * v)
    try:
        spec = azimuthal_spectrum(lambda p: fv(p) - f0(p), center, np.asarray(radii), n_theta)
    except ValueError:   # a labelling circle leaves the sheet: the mode stays unlabelled
        return -1, 0.0
    power = (spec.amplitudes**2).sum(axis=0)
    m = int(np.argmax(power))
    return m, float(power[m] / max(power.sum(), 1e-300))


def mode_classifier(problem: Any, center: Sequence[float], radii: Sequence[float]
                    ) -> Callable[[np.ndarray], tuple[int, float]]:
    """``v -> (m, purity)`` on the circles ``radii`` about ``center``."""
    return lambda v: mode_wavenumber(problem, v, center, radii)


def wrinkle_measure(problem: Any, center: Sequence[float], radii: Sequence[float], *,
                    n_theta: int = 512, exclude=()) -> Callable[[np.ndarray],
                                                                tuple[Any, Any]]:
    """``x -> (N, amplitude)``: the wrinkle number and amplitude of a state on the circles
    ``radii`` about ``center`` ((None, None) when no mode stands out).

    The returned function's ``last_relative`` is the amplitude of its last call over the
    largest mean (m = 0) deflection on the circles (None when no mode stood out): what the
    bendability path reads to notice a primary branch that slid onto wrinkles."""
    radii = np.asarray(radii, float)

    def measure(x: np.ndarray):
        spec = azimuthal_spectrum(state_sampler(problem, x), center, radii, n_theta)
        scale = max(float(np.max(np.abs(spec.mean))), 1e-300)
        wr = analyse_wrinkles(spec, exclude=exclude, min_amplitude=1e-6 * scale)
        measure.last_relative = None if wr is None else float(wr.amplitude) / scale
        return (wr.number, wr.amplitude) if wr is not None else (None, None)
    measure.last_relative = None
    return measure


def labelled_stability(problem: Any, x: np.ndarray, ctx: Any = None, *,
                       center: Sequence[float] = (0.0, 0.0),
                       radii: Sequence[float] = (0.9, 1.1, 1.5), **kw: Any):
    """:func:`fvkfem.numerics.stability.problem_stability` with every mode labelled by
    its azimuthal wavenumber on the circles ``radii`` about ``center``."""
    return problem_stability(problem, x, ctx, classify=mode_classifier(problem, center, radii),
                             **kw)
