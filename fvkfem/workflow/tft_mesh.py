"""A full-sheet FvK mesh designed from the 2D tension-field solution of the same scene.

(A centred drop run on the full disc gets the same design from the axisymmetric
tension-field theory, :func:`theory_zones`, when its 1D state is unstable to wrinkles.)

Where a scene has no axial symmetry (several drops, an off-centre drop) the wrinkles live
in the zones the tension-field (TFT) solution predicts
(:func:`fvkfem.workflow.tension_field.solve_tension_field_2d`): per drop the star-shaped
zone L_I(θ) < r < L_O(θ) about its centre. The mesh is refined only there, at the local
wrinkle wavelength, and at the contact lines' bending layers only as thin as needed;
everywhere else it is coarse.

**Wavelength estimate.** Along a tension ray of the wrinkled zone (length ℓ = L_O − L_I,
tension σ_rr = T_I R / r in TFT) the wrinkles are a plate on a "tension foundation": a
ray of length ℓ under tension σ resists a deflection of the shape sin(π s/ℓ) with the
stiffness K = π² σ / ℓ² (a string), and bending B k⁴ balances it at
k⁴ = K / B, i.e. (Cerda & Mahadevan 2003, PRL 90, 074302)

    λ(r) = 2π (B ℓ² / (π² σ_rr(r)))^(1/4),    σ_rr(r) = T_I R / r.

The wrinkle number of the zone is counted at its mid radius r_m = (L_I + L_O)/2:

    N_CM = 2π r_m / λ(r_m) = π^(1/2) r_m^(3/4) (T_I R / (B ℓ²))^(1/4)  ∝ ε^(-1/4).

Against the preferred wrinkle numbers N* of the sector energy scans (validation
``wrinkles_drop_sectors`` and ``wrinkles_refinement``, REPORT.md of 2026-12-15):
γ/Y = 1e-3, τ̄ = 0.1, θ = 90°: N* = 19.4, 27.0, 38.6, 48.6, 67.3 at ε⁻¹ = 1e3 .. 1e5,
N*/N_CM = 1.04, 1.10, 1.16, 1.11, 1.14; γ/Y = 2e-3, τ̄ = 0.07, θ = 75°, ε⁻¹ = 1e3:
N* = 16.2, N*/N_CM = 1.04. The estimate is 4–16 % low (mean 10 %) and the mesh is
designed for ``N_design = SAFETY x N_CM`` (SAFETY = 1.1). (The Lamé annulus is not a
drop: there ℓ is not the zone's only length and N*/N_CM = 0.5; not used for annuli.)

**How fine.** Measured on the sector of the quickstart drop (γ/Y = 1e-3, τ̄ = 0.1,
ε⁻¹ = 1e3, m = 20), against ~20 elements per wavelength and h = ℓ*/3 at the contact
line: at n = 6, 8, 10, 14 elements per wavelength the wrinkle amplitude is +9.9, +7.3,
+5.0, +2.2 %, the hoop-stress relaxation −6.4, −4.6, −3.0, −1.4 % and the wrinkling
energy gain +48, +34, +22, +9 % off, while T_I, L_I, L_O and the stress extent move by
< 0.5 %; h = ℓ*/1.5 and ℓ* (instead of ℓ*/3) change T_I by 1e-5 and 2e-5, φ by 5e-4
and 1e-3, the amplitude by 0.5 and 1.2 %, the hoop relaxation by 0.03 and 0.1 %. The
defaults, n = 8 and h = ℓ* at the contact line, keep the extents and T_I within 0.5 %
and the hoop relaxation within ~5 % at a fraction of the cost of the default mesh.

**Sizes** (lengths in units of the first drop's R, before ``refinement``):

* in drop k's zone, grown by ``margin`` (relative) on each side: h = 2π r / (N_k n),
  n = ``elements_per_wavelength`` (r from the drop's centre), the zone's radii as
  Fourier series of θ (:class:`fvkfem.geometry.spec.Zone`, 8 harmonics) enclosing the
  TFT's per-direction extents (:func:`envelope_fit`);
* the contact-line bending layer ℓ* = (B / T_I)^(1/2): h = ℓ* / ``layer_elements``
  within ``layer_band`` ℓ* of each contact line (defaults 1 and 1; the default mesh uses
  ℓ*/3 within 2 ℓ*, for boundary-layer accuracy; here the layer only has to carry the
  wrinkles through and T_I, φ are read outside it);
* wet discs h = 0.1, far field R_out / 20, grading 0.3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fvkfem.case.scene import Scene
from fvkfem.geometry import MeshSpec
from fvkfem.geometry.spec import Zone

#: N_design / N_CM (the estimate is 4-16 % below the sector runs' preferred N*)
SAFETY = 1.1
#: elements per design wavelength 2 pi r / N_design in the zones
ELEMENTS_PER_WAVELENGTH = 8.0
#: Fourier harmonics of the zone radii
HARMONICS = 8


def wavelength(B: float, T: float, ray_length: float) -> float:
    """λ = 2π (B ℓ² / (π² T))^(1/4): the wrinkle wavelength on a tension ray of length ℓ
    under tension T (any consistent units)."""
    return 2.0 * math.pi * (B * ray_length ** 2 / (math.pi ** 2 * T)) ** 0.25


def cm_number(B: float, T_I: float, R: float, L_I: float, L_O: float) -> float:
    """N_CM = 2π r_m / λ(r_m), r_m = (L_I + L_O)/2, σ_rr(r_m) = T_I R / r_m, ℓ = L_O − L_I
    (module docstring)."""
    r_m, ell = 0.5 * (L_I + L_O), L_O - L_I
    return 2.0 * math.pi * r_m / wavelength(B, T_I * R / r_m, ell)


def fourier_fit(theta: np.ndarray, values: np.ndarray, harmonics: int = HARMONICS
                ) -> np.ndarray:
    """Least-squares coefficients (a_0, a_1, b_1, ...) of r(θ) at the directions ``theta``."""
    cols = [np.ones_like(theta)]
    k_max = max(0, min(harmonics, (theta.size - 1) // 2))
    for k in range(1, k_max + 1):
        cols += [np.cos(k * theta), np.sin(k * theta)]
    A = np.stack(cols, axis=1)
    coef, *_ = np.linalg.lstsq(A, values, rcond=None)
    return coef


def envelope_fit(theta: np.ndarray, values: np.ndarray, *, upper: bool = True,
                 harmonics: int = HARMONICS, iterations: int = 30) -> np.ndarray:
    """Fourier coefficients of a curve above (``upper``) or below the data at every
    direction: least squares to a target raised (lowered) where the fit misses the data,
    repeated, then shifted by the remaining miss (a plain fit shifted by its worst miss
    encloses ~40 % more area for the spiky zones of neighbouring drops)."""
    sgn = 1.0 if upper else -1.0
    target = values.copy()
    for _ in range(iterations):
        miss = sgn * (values - Zone.series(tuple(fourier_fit(theta, target, harmonics)), theta))
        if miss.max() <= 0:
            break
        target = target + sgn * np.maximum(0.0, miss)
    coef = fourier_fit(theta, target, harmonics)
    coef[0] += sgn * max(0.0, float(np.max(sgn * (values - Zone.series(tuple(coef), theta)))))
    return coef


def _filled(theta: np.ndarray, values: np.ndarray, n: int = 72) -> tuple[np.ndarray,
                                                                          np.ndarray]:
    """The per-direction data on a uniform grid of ``n`` directions (periodic linear
    interpolation over directions without data)."""
    grid = 2.0 * np.pi * (np.arange(n) + 0.5) / n
    order = np.argsort(theta)
    t, v = theta[order], values[order]
    tt = np.r_[t[-1] - 2 * np.pi, t, t[0] + 2 * np.pi]
    vv = np.r_[v[-1], v, v[0]]
    return grid, np.interp(grid, tt, vv)


@dataclass
class DropDesign:
    """One drop's part of the design (units of L)."""

    index: int
    center: tuple[float, float]
    T_I: float                      # TFT, units of Y
    ell_star: float                 # (B / T_I)^(1/2)
    N_cm: float
    N_design: float
    N_spread: tuple[float, float]   # N_CM over the directions (min, max)
    zone: Zone
    core: tuple[float, float]       # radii inside the zone in every direction (checks)

    def to_dict(self, L: float) -> dict[str, Any]:
        return {"index": self.index, "T_I_tft": self.T_I, "ell_star": self.ell_star * L,
                "N_cm": self.N_cm, "N_design": self.N_design,
                "N_cm_over_directions": list(self.N_spread),
                "zone_mean_radii": [self.zone.r_in[0] * L, self.zone.r_out[0] * L],
                "core": [self.core[0] * L, self.core[1] * L]}


@dataclass
class TFTMeshDesign:
    """The spec and what it was designed from."""

    spec: MeshSpec
    drops: list[DropDesign]
    notes: list[str] = field(default_factory=list)
    elements_per_wavelength: float = ELEMENTS_PER_WAVELENGTH

    @property
    def N(self) -> float:
        return max(d.N_design for d in self.drops)

    def checks(self) -> list[tuple[tuple[float, float], float, float, float, float]]:
        """(centre, N, r_lo, r_hi, elements per wavelength) per drop: the circles on
        which the resolution of the wrinkles is checked before meshing (inside the zone
        in every direction)."""
        n = 0.95 * self.elements_per_wavelength      # the size field's own rounding
        return [(d.center, d.N_design, *d.core, n) for d in self.drops
                if d.core[1] > d.core[0]]

    def to_dict(self, L: float) -> dict[str, Any]:
        return {"method": "fvkfem.workflow.tft_mesh: refined in the 2D tension-field "
                          "wrinkled zones at h = 2 pi r / (N_design n), N_design = "
                          f"{SAFETY:g} N_CM, N_CM = pi^(1/2) r_m^(3/4) (T_I R/(B l^2))^(1/4)",
                "elements_per_wavelength": self.elements_per_wavelength,
                "drops": [d.to_dict(L) for d in self.drops], "notes": list(self.notes)}


def drop_design(scene: Scene, k: int, tft_drop: dict[str, Any], B_nd: float, *,
                margin: float = 0.15,
                elements_per_wavelength: float = ELEMENTS_PER_WAVELENGTH,
                N_min: float | None = None) -> DropDesign | None:
    """Drop ``k``'s zone and wrinkle number from its entry of
    ``TensionField2D.to_dict()["drops"]`` (SI); None if TFT predicts no wrinkles there.
    ``B_nd``: the bending modulus in problem units (B / (Y L^2)). ``N_min``: a second
    estimate of the wrinkle number (the 1D critical m of a centred drop); N_design is
    then max(SAFETY N_CM, N_min)."""
    L, Y = scene.length_scale, scene.Y
    zone = tft_drop.get("wrinkled_zone")
    if not zone:
        return None
    per = zone["per_direction"]
    th = np.asarray(per["angle"], float)
    lo = np.asarray(per["L_I"], float) / L
    hi = np.asarray(per["L_O"], float) / L
    if th.size < 3:
        return None
    dn = scene.drops_nd[k]
    T_I = float(tft_drop["T_I"]) / Y
    N_dir = np.array([cm_number(B_nd, T_I, dn.radius, a, b) for a, b in zip(lo, hi)])
    N_cm = float(np.median(N_dir))
    N_design = max(SAFETY * N_cm, float(N_min or 0.0))
    grid, lo_g = _filled(th, lo)
    _, hi_g = _filled(th, hi)
    lo_t, hi_t = lo_g * (1.0 - margin), hi_g * (1.0 + margin)
    c_in, c_out = envelope_fit(grid, lo_t, upper=False), envelope_fit(grid, hi_t)
    # rounded (1e-4 R, 4 digits): the same scene gives the same mesh (and cache key) even
    # when its tension field differs in the last digits between runs (threaded solvers)
    c_in, c_out = np.round(c_in, 4), np.round(c_out, 4)
    c_in[0] -= 1e-4
    c_out[0] += 1e-4
    h = float(f"{2.0 * math.pi / (N_design * elements_per_wavelength):.4g}")
    z = Zone(center=tuple(dn.center), r_in=tuple(c_in), r_out=tuple(c_out), h=h, r_ref=1.0)
    return DropDesign(k, tuple(dn.center), T_I, math.sqrt(B_nd / T_I), N_cm, N_design,
                      (float(N_dir.min()), float(N_dir.max())), z,
                      (float(np.max(lo)), float(np.min(hi))))


def theory_zones(scene: Scene, drops: Any, directions: int = 36) -> dict[str, Any] | None:
    """The wrinkled zones of the isolated-drop theory (``Reference.drops``: T_I and the
    circle L_I < r < L_O about each drop, SI) in the shape of
    ``TensionField2D.to_dict()`` that :func:`design_spec` reads; None if no drop wrinkles.
    For a centred drop this is the axisymmetric tension-field solution of the paper
    (the reference of its run), so the full disc gets the same design as a scene whose
    zones come from the 2D tension field."""
    L, out, any_zone = scene.length_scale, [], False
    th = (2.0 * np.pi * (np.arange(directions) + 0.5) / directions).tolist()
    for d in drops:
        T_I = (d.theory or {}).get("T_I")
        if not T_I:
            return None
        if d.L_I is None or d.L_O is None:
            out.append({"T_I": float(T_I), "wrinkled_zone": None})
            continue
        any_zone = True
        out.append({"T_I": float(T_I), "wrinkled_zone": {"per_direction": {
            "angle": th, "L_I": [d.L_I * L] * directions, "L_O": [d.L_O * L] * directions}}})
    if not any_zone:
        return None
    return {"drops": out, "source": "the isolated-drop tension-field theory "
                                    "(fvkfem.theory.finite_size.predict)"}


def design_spec(scene: Scene, tft: dict[str, Any], *, eps_inv: float | None = None,
                refinement: float = 1.0,
                elements_per_wavelength: float = ELEMENTS_PER_WAVELENGTH,
                layer_elements: float = 1.0, layer_band: float = 1.0,
                margin: float = 0.15, grading: float = 0.3,
                N_min: float | None = None) -> TFTMeshDesign:
    """The mesh of ``scene`` designed from its 2D tension-field solution ``tft``
    (``TensionField2D.to_dict()``, SI; or :func:`theory_zones`, whose ``source`` the
    notes name) at bendability ``eps_inv`` (default: the scene's); module docstring for
    the rules. ``N_min``: see :func:`drop_design`."""
    bend = scene.bendability
    B_nd = scene.D_nd if (eps_inv is None or not bend) else scene.D_at(eps_inv)
    drops = []
    for k, td in enumerate(tft.get("drops") or []):
        d = drop_design(scene, k, td, B_nd, margin=margin,
                        elements_per_wavelength=elements_per_wavelength, N_min=N_min)
        if d is not None:
            drops.append(d)
    T_I = [float(td["T_I"]) / scene.Y for td in tft.get("drops") or []]
    ell = math.sqrt(B_nd / max(min(T_I), 1e-300)) if T_I else math.sqrt(B_nd)
    R0 = min(d.radius for d in scene.drops_nd) if scene.drops_nd else 1.0
    h_contact = float(f"{min(ell / layer_elements, R0 / 20.0):.4g}")
    R_out = scene.outer_radius_nd
    h_far = R_out / 20.0
    kw: dict[str, Any] = {}
    if scene.slope_bc == "clamped":       # the clamped slope's layer (l_bc, as default_spec)
        lbc = math.sqrt(B_nd * scene.Y / scene.bendability_tension) if \
            scene.bendability_tension else ell
        kw.update(h_outer=min(lbc / layer_elements, h_far), outer_band=layer_band * lbc)
    source = tft.get("source", "the 2D tension-field solution")
    notes = [f"designed from {source}: l* = {ell:.4g} R, h_contact "
             f"= l*/{layer_elements:g} within {layer_band:g} l*"]
    for d in drops:
        notes.append(f"drop {d.index + 1}: wrinkled zone {d.core[0]:.3g}..{d.core[1]:.3g} R "
                     f"(all directions; +-{margin:.0%}), N_CM = {d.N_cm:.3g} "
                     f"({d.N_spread[0]:.3g}..{d.N_spread[1]:.3g} over directions), "
                     f"N_design = {d.N_design:.3g}" +
                     (f" (at least the 1D critical m = {N_min:g})" if N_min else "") +
                     f", {elements_per_wavelength:g} elements per wavelength")
    spec = MeshSpec(h_far=h_far, h_contact=h_contact,
                    contact_band=float(f"{layer_band * ell:.4g}"),
                    h_wet=min(0.1, h_far), zones=tuple(d.zone for d in drops),
                    grading=grading, refinement=refinement, notes=tuple(notes), **kw)
    return TFTMeshDesign(spec, drops, notes, elements_per_wavelength)
