"""Classical closed forms used to verify the FEM code (design.md, reference theory item 6, 5).

Sign convention here: the deflection w is positive *along the load* q (classical plate
tables).  With z up and q pushing toward -z, the FEM deflection is -w.

* Circular plate of radius a, flexural rigidity D, uniform pressure q:
  clamped  w(r) = q (a^2 - r^2)^2 / (64 D),                 w(0) = q a^4/(64 D);
  simply supported  w(r) = q (a^2 - r^2)/(64 D) [(5+nu)/(1+nu) a^2 - r^2],
  w(0) = (5+nu) q a^4 / (64 (1+nu) D).
* Pre-tensioned plate D lap^2 w - T lap w = q (kappa^2 = T/D):
  w = q (a^2 - r^2)/(4T) - c [I0(kappa a) - I0(kappa r)],
  clamped (w'(a) = 0):           c = q a / (2 T kappa I1(kappa a)),
  simply supported (M_r(a) = 0): c = (1+nu) q / (2 T kappa^2 [I0(kappa a) - (1-nu) I1(kappa a)/(kappa a)]).
  Limits: D -> 0 gives the membrane q (a^2 - r^2)/(4T); T -> 0 the plate formulas above
  (evaluated by a cancellation-free power series for kappa a < 2).
* Axisymmetric buckling under radial compression N: D lap^2 w + N lap w = 0, w = c1 + c2
  J0(beta r), beta^2 = N/D.  Clamped: J1(beta a) = 0 -> N_cr = j_{1,1}^2 D/a^2 = 14.682 D/a^2;
  simply supported: z J0(z) - (1-nu) J1(z) = 0 (z = beta a) -> 4.198 D/a^2 at nu = 0.3.
* Lame annulus R_in < r < R_out with sigma_rr(R_in) = T_in, sigma_rr(R_out) = T_out:
  sigma_rr = A + B/r^2, sigma_tt = A - B/r^2; hoop compression at R_in once
  tau = T_in/T_out > tau_c = 2 R_out^2/(R_in^2 + R_out^2).
* Lame tension-field solution (tau > tau_c): sigma_tt = 0, sigma_rr = T_in R_in/r for
  R_in < r < L; outside A (1 + L^2/r^2), A (1 - L^2/r^2), A = T_in R_in/(2L); L is the
  smaller root of T_in R_in (R_out^2 + L^2) = 2 T_out L R_out^2 (L = tau R_in/2 for an
  infinite sheet).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq
from scipy.special import ive, j0, j1, jn_zeros

from fvkfem.errors import InputError, ModelValidityError

__all__ = [
    "flexural_rigidity",
    "plate_deflection",
    "plate_center_deflection",
    "tensioned_plate_deflection",
    "buckling_coefficient",
    "buckling_load",
    "LameAnnulus",
    "lame_annulus",
    "LameTensionField",
    "lame_tension_field",
    "lame_onset_ratio",
]

_EDGES = ("clamped", "simply_supported")


def _edge(edge: str) -> str:
    e = str(edge).replace("-", "_").replace(" ", "_").lower()
    if e in ("ss", "simply", "simply_supported", "pinned"):
        e = "simply_supported"
    if e not in _EDGES:
        raise InputError(f"edge = {edge!r} is invalid; allowed: clamped, simply_supported",
                         path="edge", value=edge, allowed="clamped | simply_supported")
    return e


def _pos(name: str, v: float) -> float:
    v = float(v)
    if not math.isfinite(v) or v <= 0:
        raise InputError(f"{name} = {v!r} is invalid; allowed: a finite number > 0", path=name,
                         value=v, allowed="finite number > 0")
    return v


def flexural_rigidity(E: float, t: float, nu: float) -> float:
    """D = E t^3 / (12 (1 - nu^2))."""
    return E * t**3 / (12.0 * (1.0 - nu**2))


def plate_deflection(r, q: float, a: float, D: float, nu: float = 0.3,
                     edge: str = "clamped") -> np.ndarray:
    """Small-deflection circular plate under uniform pressure (w along the load)."""
    e = _edge(edge)
    r = np.asarray(r, dtype=float)
    if e == "clamped":
        return q * (a**2 - r**2) ** 2 / (64.0 * D)
    return q * (a**2 - r**2) / (64.0 * D) * ((5.0 + nu) / (1.0 + nu) * a**2 - r**2)


def plate_center_deflection(q: float, a: float, D: float, nu: float = 0.3,
                            edge: str = "clamped") -> float:
    """w(0): q a^4/(64 D) clamped, (5+nu) q a^4/(64 (1+nu) D) simply supported."""
    return float(plate_deflection(0.0, q, a, D, nu, edge))


def _tensioned_series(r: np.ndarray, q: float, a: float, D: float, kappa: float, nu: float,
                      e: str, nterms: int = 60) -> np.ndarray:
    """Power-series form of the pre-tensioned plate solution, exact for any kappa a.

    w = q (a^2 - r^2) / (4 D G) [ (G - 1)/kappa^2 - sum_{m>=2} 4 kappa^(2m-4) h_m / (4^m m!^2) ]
    with h_m = (a^(2m) - r^(2m))/(a^2 - r^2) and G = 2 I1(ka)/(ka) (clamped) or
    G = 2 [I0(ka) - (1-nu) I1(ka)/(ka)] / (1+nu) (simply supported); (G-1)/kappa^2 is
    summed term by term, so there is no cancellation as kappa -> 0.
    """
    k2 = kappa**2
    A2 = a**2
    R2 = r**2
    g1 = 0.0  # (G - 1)/kappa^2
    s = np.zeros_like(r)
    fact = 1.0  # m!
    for m in range(1, nterms):
        fact *= m
        base = (A2 / 4.0) ** m * k2 ** (m - 1)
        if e == "clamped":
            g1 += base / (fact * fact * (m + 1))
        else:
            g1 += 2.0 / (1.0 + nu) * base * (1.0 / fact**2 - (1.0 - nu) / (2.0 * fact * fact * (m + 1)))
        if m >= 2:
            h = sum(A2**j * R2 ** (m - 1 - j) for j in range(m))
            s = s + 4.0 * k2 ** (m - 2) * h / (4.0**m * fact**2)
    G = 1.0 + k2 * g1
    return q * (A2 - R2) / (4.0 * D * G) * (g1 - s)


def tensioned_plate_deflection(r, q: float, a: float, D: float, T: float, nu: float = 0.3,
                               edge: str = "clamped") -> np.ndarray:
    """Pre-tensioned circular plate D lap^2 w - T lap w = q, w(a) = 0 (w along the load).

    T > 0 tension, D >= 0 (D = 0: pure membrane q (a^2 - r^2)/(4T)); T = 0 falls back to the
    plate formulas.  Modified Bessel functions are used exponentially scaled.
    """
    e = _edge(edge)
    r = np.asarray(r, dtype=float)
    a = _pos("a", a)
    if D < 0 or T < 0:
        raise InputError("D and T must be >= 0", path="D/T", value=(D, T), allowed=">= 0")
    if D == 0:
        if T == 0:
            raise InputError("D = T = 0: no stiffness", path="D/T", value=(D, T),
                             allowed="D > 0 or T > 0")
        return q * (a**2 - r**2) / (4.0 * T)
    if T == 0:
        return plate_deflection(r, q, a, D, nu, e)
    kappa = math.sqrt(T / D)
    ka = kappa * a
    if ka < 2.0:
        return _tensioned_series(r, q, a, D, kappa, nu, e)
    # (I0(ka) - I0(kr)) e^{-ka}
    diff = ive(0, ka) - ive(0, kappa * r) * np.exp(kappa * (r - a))
    if e == "clamped":
        c_diff = q * a / (2.0 * T * kappa * ive(1, ka)) * diff
    else:
        c_diff = (1.0 + nu) * q / (2.0 * T * kappa**2 * (ive(0, ka) - (1.0 - nu) * ive(1, ka) / ka)) * diff
    return q * (a**2 - r**2) / (4.0 * T) - c_diff


def buckling_coefficient(edge: str = "clamped", nu: float = 0.3) -> float:
    """N_cr a^2 / D of a circular plate under uniform radial compression (axisymmetric mode).

    clamped: j_{1,1}^2 (first zero of J1); simply supported: z^2 with z the first root of
    z J0(z) - (1 - nu) J1(z) = 0.
    """
    e = _edge(edge)
    if e == "clamped":
        return float(jn_zeros(1, 1)[0] ** 2)
    if not -1.0 < nu < 1.0:
        raise InputError(f"nu = {nu!r} invalid; allowed: -1 < nu < 1", path="nu", value=nu,
                         allowed="-1 < nu < 1")
    f = lambda z: z * j0(z) - (1.0 - nu) * j1(z)  # noqa: E731
    # first root lies below the first zero of J0 (2.405): f(0+) ~ z(1+nu)/2 > 0, f(2.405) < 0
    z = brentq(f, 1e-6, 2.404825557695773, xtol=1e-15)
    return z * z


def buckling_load(D: float, a: float, edge: str = "clamped", nu: float = 0.3) -> float:
    """N_cr [N/m] = buckling_coefficient * D / a^2."""
    return buckling_coefficient(edge, nu) * D / a**2


@dataclass(frozen=True)
class LameAnnulus:
    """Lame field sigma_rr = A + B/r^2, sigma_tt = A - B/r^2 (tractions T_in, T_out)."""

    T_in: float
    T_out: float
    R_in: float
    R_out: float
    A: float
    B: float

    @property
    def compressed(self) -> bool:
        """Hoop compression at R_in (tau > tau_c)."""
        return self.A - self.B / self.R_in**2 < 0

    def sigma_rr(self, r):
        r = np.asarray(r, dtype=float)
        return self.A + self.B / r**2

    def sigma_tt(self, r):
        r = np.asarray(r, dtype=float)
        return self.A - self.B / r**2

    def u_r(self, r, Y: float, nu: float):
        """Radial displacement r (sigma_tt - nu sigma_rr)/Y."""
        r = np.asarray(r, dtype=float)
        return r * (self.sigma_tt(r) - nu * self.sigma_rr(r)) / Y

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__, compressed=self.compressed)


def lame_annulus(T_in: float, T_out: float, R_in: float, R_out: float | None) -> LameAnnulus:
    """Lame solution with sigma_rr(R_in) = T_in, sigma_rr(R_out) = T_out (R_out=None: infinite)."""
    R_in = _pos("R_in", R_in)
    if R_out is None:
        return LameAnnulus(T_in, T_out, R_in, math.inf, T_out, (T_in - T_out) * R_in**2)
    R_out = _pos("R_out", R_out)
    if R_out <= R_in:
        raise InputError(f"R_out = {R_out} must exceed R_in = {R_in}", path="R_out", value=R_out,
                         allowed=f"R_out > {R_in}")
    B = (T_in - T_out) * R_in**2 * R_out**2 / (R_out**2 - R_in**2)
    return LameAnnulus(T_in, T_out, R_in, R_out, T_out - B / R_out**2, B)


def lame_onset_ratio(R_in: float, R_out: float | None) -> float:
    """tau_c = 2 R_out^2 / (R_in^2 + R_out^2) (2 for an infinite sheet)."""
    if R_out is None:
        return 2.0
    return 2.0 * R_out**2 / (R_in**2 + R_out**2)


@dataclass(frozen=True)
class LameTensionField:
    """TFT of the Lame annulus; wrinkled zone R_in < r < L (L = R_in when not wrinkled)."""

    T_in: float
    T_out: float
    R_in: float
    R_out: float
    L: float
    wrinkled: bool
    tau: float
    tau_c: float

    @property
    def A(self) -> float:
        return self.T_in * self.R_in / (2.0 * self.L) if self.wrinkled else lame_annulus(
            self.T_in, self.T_out, self.R_in, None if math.isinf(self.R_out) else self.R_out).A

    def _lame(self) -> LameAnnulus:
        return lame_annulus(self.T_in, self.T_out, self.R_in,
                            None if math.isinf(self.R_out) else self.R_out)

    def sigma_rr(self, r):
        r = np.asarray(r, dtype=float)
        if not self.wrinkled:
            return self._lame().sigma_rr(r)
        A = self.A
        return np.where(r <= self.L, self.T_in * self.R_in / r, A * (1.0 + self.L**2 / r**2))

    def sigma_tt(self, r):
        r = np.asarray(r, dtype=float)
        if not self.wrinkled:
            return self._lame().sigma_tt(r)
        A = self.A
        return np.where(r <= self.L, 0.0, A * (1.0 - self.L**2 / r**2))

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


def lame_tension_field(T_in: float, T_out: float, R_in: float,
                       R_out: float | None = None) -> LameTensionField:
    """Tension-field solution of the annulus (tau = T_in/T_out).

    L = R_out tau R_in / (R_out + sqrt(R_out^2 - tau^2 R_in^2)) (smaller root, written without
    cancellation), -> tau R_in/2 as R_out -> inf.  ModelValidityError when tau R_in >= R_out
    (the wrinkles would reach the outer edge).
    """
    T_in = _pos("T_in", T_in)
    T_out = _pos("T_out", T_out)
    R_in = _pos("R_in", R_in)
    tau = T_in / T_out
    tau_c = lame_onset_ratio(R_in, R_out)
    Ro = math.inf if R_out is None else _pos("R_out", R_out)
    if Ro <= R_in:
        raise InputError(f"R_out = {R_out} must exceed R_in = {R_in}", path="R_out", value=R_out,
                         allowed=f"R_out > {R_in}")
    if tau <= tau_c:
        return LameTensionField(T_in, T_out, R_in, Ro, R_in, False, tau, tau_c)
    if R_out is None:
        L = tau * R_in / 2.0
    else:
        disc = Ro**2 - (tau * R_in) ** 2
        if disc <= 0:
            raise ModelValidityError(
                f"T_in/T_out = {tau:.4g} >= R_out/R_in = {Ro / R_in:.4g}: the wrinkled zone would "
                "reach the outer edge; no Lame tension-field solution")
        L = Ro * tau * R_in / (Ro + math.sqrt(disc))
    return LameTensionField(T_in, T_out, R_in, Ro, L, True, tau, tau_c)
