"""The scene: the one model object every phase of a run takes.

:meth:`Scene.from_case` turns a validated :class:`~fvkfem.case.schema.Case` into what
physics it contains and its governing numbers, and converts the units once. Pure, no I/O.

Scales:

* length ``L``: the contact-line radius R of the first drop; without drops the inner
  radius R_in of an annulus (Lame problem, L_wrinkle = tau R_in / 2); else R_out (plate).
* stress ``S`` [N/m]: T* = gamma^(2/3) Y^(1/3) with drops; the outer tension T_out for
  an annulus without drops (T_in if T_out = 0); else the plate bending scale B / R_out^2.
  S sets the nondimensional *reporting* (hoop-stress relaxation, eigenvalues).
* problem units (the ``*_nd`` fields, :class:`Units`): lengths / L, forces per length /
  Y = E t, so Y = 1, D = B/(Y L^2), T -> T/Y, p -> p L/Y, energies / (Y L^2). The 2D
  problem is built from these and nothing else.
* bendability epsilon^-1 = T_ref L^2 / B with T_ref = gamma (drops), T_in (annulus),
  T_inf (tensioned plate); ell_bc = (B / T_ref)^(1/2) (the bendo-capillary length with
  drops). :meth:`Scene.B_at` / :meth:`Scene.D_at` give B and D at another bendability.
* T_inf is estimated by the outer tension (T_pre or T_edge): exact for R_out >> R; the
  finite-size relations (paper section 4.2.1) belong to the theory package.

Top-level drop fields (``gamma``, ``contact_angle``, ``drop_radius``, ``tau_bar_inf``,
...) are those of the first drop (the one that sets L); ``drops`` holds every drop's
own numbers (:class:`DropScene`), ``drops_nd`` their problem-unit geometry and loads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, Literal

from fvkfem.case.parameters import PARAMETERS
from fvkfem.case.schema import Case, ClampedOuter, Discretization, Output
from fvkfem.errors import InputError
from fvkfem.theory.approximant import phi_coeff_approx
from fvkfem.theory.finite_size import T_OVER_L_BC_MAX

#: thresholds of :func:`validity_warnings` (declared once; shown in the reference)
VALIDITY_THRESHOLDS: dict[str, tuple[float, str]] = {
    "extensibility": (1e-2, "gamma / (E t) above this: capillary strains are not small"),
    "prestrain": (1e-2, "outer (or inner) tension / (E t) above this: strains not small"),
    "bendability": (0.1, "ell_bc / R above this (epsilon^-1 < 100): bending is not "
                         "negligible at the drop scale; TFT comparisons are not "
                         "meaningful"),
    "gap": (0.1, "ell_bc / gap above this, the gap being the distance from a contact "
                 "line to the sheet edge, the hole or another drop: boundary layers "
                 "interact"),
    "slope": (0.3, "estimated largest slope [rad] above this: the small-slope (Monge) "
                   "approximation errs by more than ~3 % (tan(phi)/phi - 1)"),
    "thin_bc": (T_OVER_L_BC_MAX, "thickness / ell_bc above this: the transverse-shear "
                                 "correction to thin-plate (FvK) bending in the boundary "
                                 "layer, of order (t/ell_bc)^2, exceeds ~3 %"),
    "thin": (0.02, "thickness / R_out above this (R_out/t < 50): transverse shear "
                   "(ignored by Kirchhoff plates) is no longer negligible"),
    "radians": (3.2, "contact_angle [deg] below this: was it given in radians?"),
}

#: beyond these the FvK model is not meaningful at all (not just approximate): the run is
#: refused before any computation (exit 3), and a computed state beyond them fails
MODEL_LIMITS: dict[str, tuple[float, str]] = {
    "slope": (3.0, "estimated or computed largest slope |grad w| above this (72 deg): the "
                   "small-slope (FvK) model does not describe the sheet"),
    "strain": (0.5, "largest membrane strain above this: the small-strain model does not "
                    "describe the sheet"),
}

#: the paper's wrinkling threshold, as printed (the theory computes 0.2296747)
_TAU_WRINKLE = 0.2297


def phi_coefficient_estimate(tau_bar: float) -> float:
    """phi / (gamma sin(theta) / Y)^(1/3) from the paper's approximant (fvkfem.theory);
    only used here to *estimate* the slope for a validity warning."""
    return float(phi_coeff_approx(tau_bar))


def plate_deflection_estimate(load: float, nu: float, tension_term: float = 0.0,
                              clamped: bool = True) -> float:
    """w0 / t of a held circular plate from q a^4/(E t^4) = (k1 + k_T) x + k3 x^3.

    k1 from linear plate theory (clamped or simply supported), k3 = 2.6 / (1 - nu^2)
    (Roark 11.11, approximate), k_T = 4 T a^2 / (E t^3) (membrane pre-tension).
    """
    if load <= 0.0:
        return 0.0
    k1 = 64.0 / (12.0 * (1 - nu ** 2)) if clamped else \
        64.0 * (1 + nu) / (12.0 * (5 + nu) * (1 - nu ** 2))
    k1 += tension_term
    k3 = 2.6 / (1 - nu ** 2)
    lo, hi = 0.0, min(load / k1, (load / k3) ** (1 / 3))  # root lies below both
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if k1 * mid + k3 * mid ** 3 < load else (lo, mid)
    return 0.5 * (lo + hi)


@dataclass(frozen=True)
class Units:
    """Problem units: lengths in L [m], forces per length in Y = E t [N/m]."""

    length: float
    force_per_length: float

    def tension_nd(self, T: float) -> float:
        return T / self.force_per_length

    def pressure_nd(self, p: float) -> float:
        return p * self.length / self.force_per_length

    def bending_nd(self, B: float) -> float:
        return B / (self.force_per_length * self.length ** 2)

    def bending_si(self, D: float) -> float:
        return D * self.force_per_length * self.length ** 2

    def energy_si(self, e: float) -> float:
        return e * self.force_per_length * self.length ** 2


@dataclass(frozen=True)
class NondimDrop:
    """A drop in problem units: lengths / L, surface tension / Y, angle in radians."""

    radius: float
    center: tuple[float, float]
    gamma: float
    theta: float


@dataclass(frozen=True)
class DropScene:
    """One drop's own numbers (SI unless stated): the references of that drop.

    ``tau_bar_inf`` = T_inf/(gamma^2 Y sin^2 theta)^(1/3), ``gamma_tilde`` = gamma/Y,
    ``bendability`` = gamma R^2/B, ``ell_bc`` = (B/gamma)^(1/2), ``T_star`` =
    gamma^(2/3) Y^(1/3).
    """

    index: int
    radius: float
    center: tuple[float, float]
    gamma: float
    contact_angle: float                     # [deg]
    gamma_tilde: float
    tau_bar_inf: float
    bendability: float
    ell_bc: float
    T_star: float


@dataclass(frozen=True)
class Scene:
    """What physics a case contains, in SI and in nondimensional form."""

    # scales
    length_scale: float                      # L [m]
    length_scale_kind: Literal["drop_radius", "inner_radius", "sheet_radius"]
    stress_scale: float                      # S [N/m]
    stress_scale_kind: Literal["elastocapillary", "boundary_tension", "plate_bending"]
    # material
    young_modulus: float                     # E [Pa]
    thickness: float                         # t [m]
    nu: float
    Y: float                                 # E t [N/m]
    B: float                                 # E t^3 / (12 (1 - nu^2)) [N m]
    # geometry, SI
    outer_radius: float                      # R_out [m]
    inner_radius: float | None               # R_in [m]
    # what exists
    has_drops: bool
    n_drops: int
    has_pressure: bool
    is_annulus: bool
    is_axisymmetric: bool                    # geometry + loads invariant by rotation
    use_axisymmetric_1d: bool                # model.axisymmetric: run the 1D solver
    use_tension_field: bool                  # model.tension_field: the relaxed membrane
    needs_stability: bool
    needs_continuation: bool
    seeded_start: bool                       # model.initial_state: tension_field
    # boundary conditions
    outer_bc: Literal["clamped", "load"]
    outer_tension: float                     # T_pre or T_edge [N/m]
    inner_tension: float | None              # T_in [N/m]
    slope_bc: Literal["free", "clamped"]
    pressure: float                          # q [Pa], pushes toward -z
    sector: str | float                      # "none" | "auto" | angle [deg]
    # derived numbers
    T_inf: float                             # far-field tension estimate [N/m]
    bendability_tension: float | None        # T_ref [N/m] in epsilon^-1 = T_ref L^2/B
    bendability: float | None                # epsilon^-1
    ell_bc: float | None                     # (B / T_ref)^(1/2) [m]
    gamma: float | None                      # first drop [N/m]
    contact_angle: float | None              # first drop [deg]
    drop_radius: float | None                # first drop R [m]
    T_star: float | None                     # gamma^(2/3) Y^(1/3) [N/m]
    gamma_tilde: float | None                # gamma / Y
    tau_inf: float | None                    # T_inf / (gamma^2 Y)^(1/3)
    tau_bar_inf: float | None                # T_inf / (gamma^2 Y sin^2 theta)^(1/3)
    annulus_tension_ratio: float | None      # T_in / T_out
    annulus_onset_ratio: float | None        # 2 R_out^2 / (R_in^2 + R_out^2)
    expects_wrinkles: bool | None            # leading-order membrane prediction:
    #   tau_bar_inf < 0.2297 (drops), T_in/T_out > tau_c (annulus), None (plates)
    plate_load: float                        # q R_out^4 / (E t^4)
    # problem units (lengths / L, forces per length / Y)
    outer_radius_nd: float
    inner_radius_nd: float | None
    D_nd: float                              # B / (Y L^2)
    outer_tension_nd: float                  # T_out / Y
    inner_tension_nd: float | None           # T_in / Y
    pressure_nd: float                       # q L / Y
    drops_nd: tuple[NondimDrop, ...] = ()
    drops: tuple[DropScene, ...] = ()
    continuation: dict[str, Any] | None = None  # resolved: stop and spacing filled in
    # what to compute and write (the case's sections, read by the phases)
    name: str = "case"
    discretization: Discretization = field(default_factory=Discretization)
    output: Output = field(default_factory=Output)
    #: the validated case the scene was made from (Scene.at re-derives from it)
    source: Case | None = field(default=None, repr=False, compare=False)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_case(cls, case: Case) -> "Scene":
        s, b = case.sheet, case.boundary
        E, t, nu = s.young_modulus, s.thickness, s.poisson_ratio
        Y = E * t
        B = E * t ** 3 / (12.0 * (1.0 - nu ** 2))
        R_out, R_in = s.radius, s.inner_radius
        T_out = case.outer_tension
        T_in = b.inner.tension if b.inner is not None else None
        q = case.loads.pressure
        d0 = case.drops[0] if case.drops else None

        if d0 is not None:
            L, L_kind = d0.radius, "drop_radius"
            T_star = (d0.surface_tension ** 2 * Y) ** (1.0 / 3.0)
            S, S_kind = T_star, "elastocapillary"
            T_ref: float | None = d0.surface_tension
        elif R_in is not None:
            L, L_kind = R_in, "inner_radius"
            T_star = None
            S, S_kind = (T_out if T_out > 0 else T_in), "boundary_tension"
            T_ref = T_in
        else:
            L, L_kind = R_out, "sheet_radius"
            T_star = None
            S, S_kind = B / R_out ** 2, "plate_bending"
            T_ref = T_out if T_out > 0 else None

        gamma_tilde = tau = tau_bar = None
        if d0 is not None:
            g, th = d0.surface_tension, math.radians(d0.contact_angle)
            gamma_tilde = g / Y
            tau = T_out / (g ** 2 * Y) ** (1.0 / 3.0)
            tau_bar = T_out / (g ** 2 * Y * math.sin(th) ** 2) ** (1.0 / 3.0)

        cont = None
        if case.continuation is not None:
            c = case.continuation
            physical = {"pressure": q, "pretension": T_out,
                        "bendability": T_ref * L ** 2 / B if T_ref else None}
            spacing = c.spacing if c.spacing != "auto" else PARAMETERS[c.parameter].spacing
            cont = {"parameter": c.parameter, "start": c.start,
                    "stop": c.stop if c.stop is not None else physical[c.parameter],
                    "spacing": spacing, "initial_steps": c.initial_steps,
                    "max_steps": c.max_steps}

        return cls(
            length_scale=L, length_scale_kind=L_kind, stress_scale=S,
            stress_scale_kind=S_kind, young_modulus=E, thickness=t, nu=nu, Y=Y, B=B,
            outer_radius=R_out, inner_radius=R_in,
            has_drops=bool(case.drops), n_drops=len(case.drops), has_pressure=q != 0.0,
            is_annulus=R_in is not None, is_axisymmetric=case.is_axisymmetric,
            use_axisymmetric_1d=case.model.axisymmetric,
            use_tension_field=case.model.tension_field,
            needs_stability=case.model.stability,
            needs_continuation=case.continuation is not None,
            seeded_start=case.model.initial_state == "tension_field",
            outer_bc="clamped" if isinstance(b.outer, ClampedOuter) else "load",
            outer_tension=T_out, inner_tension=T_in, slope_bc=b.slope, pressure=q,
            sector=case.discretization.sector,
            T_inf=T_out, bendability_tension=T_ref,
            bendability=T_ref * L ** 2 / B if T_ref else None,
            ell_bc=math.sqrt(B / T_ref) if T_ref else None,
            gamma=d0.surface_tension if d0 else None,
            contact_angle=d0.contact_angle if d0 else None,
            drop_radius=d0.radius if d0 else None,
            T_star=T_star, gamma_tilde=gamma_tilde, tau_inf=tau, tau_bar_inf=tau_bar,
            annulus_tension_ratio=(T_in / T_out if T_in is not None and T_out > 0
                                   else None),
            annulus_onset_ratio=(2 * R_out ** 2 / (R_in ** 2 + R_out ** 2)
                                 if R_in is not None else None),
            expects_wrinkles=_expects_wrinkles(tau_bar, T_in, T_out, R_in, R_out),
            plate_load=q * R_out ** 4 / (E * t ** 4),
            outer_radius_nd=R_out / L,
            inner_radius_nd=R_in / L if R_in is not None else None,
            D_nd=B / (Y * L ** 2), outer_tension_nd=T_out / Y,
            inner_tension_nd=T_in / Y if T_in is not None else None,
            pressure_nd=q * L / Y,
            drops_nd=tuple(NondimDrop(d.radius / L, (d.center[0] / L, d.center[1] / L),
                                      d.surface_tension / Y,
                                      math.radians(d.contact_angle))
                           for d in case.drops),
            drops=tuple(_drop_scene(i, d, Y, B, T_out) for i, d in enumerate(case.drops)),
            continuation=cont, name=case.name, discretization=case.discretization,
            output=case.output, source=case,
        )

    # ------------------------------------------------------------------ helpers
    @property
    def units(self) -> Units:
        """Problem units: L and Y (the module docstring)."""
        return Units(self.length_scale, self.Y)

    def B_at(self, bendability: float) -> float:
        """B [N m] giving epsilon^-1 = ``bendability``: B = T_ref L^2 / epsilon^-1."""
        if self.bendability_tension is None:
            raise InputError("continuation in bendability needs a drop or an annulus",
                             path="continuation.parameter", value="bendability",
                             allowed="pretension | pressure for this scene")
        return self.bendability_tension * self.length_scale ** 2 / bendability

    def D_at(self, bendability: float) -> float:
        """Problem-unit bending modulus D = B/(Y L^2) at epsilon^-1 = ``bendability``."""
        return self.units.bending_nd(self.B_at(bendability))

    def drop_center(self, index: int = 0) -> tuple[float, float]:
        """Centre of drop ``index`` in problem units ((0, 0) without drops: the sheet's
        centre, about which an annulus or a plate is analysed)."""
        return tuple(self.drops_nd[index].center) if self.drops_nd else (0.0, 0.0)

    def at(self, parameter: str, value: float) -> "Scene":
        """The same scene with the continuation parameter's case value set to ``value``
        (pressure or pretension: the case key of :data:`fvkfem.case.parameters.PARAMETERS`)."""
        key = PARAMETERS[parameter].case_key(self)
        if key is None or self.source is None:
            raise InputError(f"the scene cannot be re-derived at another {parameter}",
                             path="continuation.parameter", value=parameter,
                             allowed="pressure | pretension")
        return Scene.from_case(_case_with(self.source, key, float(value)))

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable dict of the numbers (tuples become lists; the case sections
        and the source case are in the run record's ``case``)."""
        skip = {"discretization", "output", "source"}
        return _jsonable({f.name: _plain(getattr(self, f.name)) for f in fields(self)
                          if f.name not in skip})


def _drop_scene(i: int, d: Any, Y: float, B: float, T_out: float) -> DropScene:
    g, th = d.surface_tension, math.radians(d.contact_angle)
    return DropScene(index=i, radius=d.radius, center=tuple(d.center), gamma=g,
                     contact_angle=d.contact_angle, gamma_tilde=g / Y,
                     tau_bar_inf=T_out / (g ** 2 * Y * math.sin(th) ** 2) ** (1.0 / 3.0),
                     bendability=g * d.radius ** 2 / B, ell_bc=math.sqrt(B / g),
                     T_star=(g ** 2 * Y) ** (1.0 / 3.0))


def _case_with(case: Case, key: str, value: float) -> Case:
    """A copy of ``case`` with the section value at dotted ``key`` replaced."""
    head, _, rest = key.partition(".")
    section = getattr(case, head)
    if not rest:
        return case.model_copy(update={head: value})
    return case.model_copy(update={head: _case_with(section, rest, value)})


def _plain(v: Any) -> Any:
    """Dataclasses (drops) as dicts, everything else as is."""
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    if hasattr(v, "__dataclass_fields__"):
        return {f.name: _plain(getattr(v, f.name)) for f in fields(v)}
    return v


def _expects_wrinkles(tau_bar: float | None, T_in: float | None, T_out: float,
                      R_in: float | None, R_out: float) -> bool | None:
    """Leading-order membrane prediction of hoop compression (None: no criterion)."""
    if tau_bar is not None:  # drops: the first drop decides
        return tau_bar < _TAU_WRINKLE
    if T_in is not None and R_in is not None:  # Lame annulus
        return T_out == 0 or T_in / T_out > 2 * R_out ** 2 / (R_in ** 2 + R_out ** 2)
    return None


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    return x


def validity_warnings(case: Case) -> list[str]:
    """Where the model (FvK: small strain, small slope; TFT: high bendability) stops
    holding for this case; thresholds in :data:`VALIDITY_THRESHOLDS`. [] when none."""
    sc = Scene.from_case(case)
    th = {k: v[0] for k, v in VALIDITY_THRESHOLDS.items()}
    out: list[str] = []
    if sc.thickness / sc.outer_radius > th["thin"]:
        out.append(f"sheet.thickness: R_out/t = {sc.outer_radius / sc.thickness:.3g} "
                   f"< {1 / th['thin']:g}: not a thin plate (transverse shear ignored)")
    if sc.outer_tension / sc.Y > th["prestrain"]:
        out.append(f"boundary.outer: tension/(E t) = {sc.outer_tension / sc.Y:.3g} > "
                   f"{th['prestrain']:g}: pre-strain not small")
    if sc.inner_tension is not None and sc.inner_tension / sc.Y > th["prestrain"]:
        out.append(f"boundary.inner.tension: T_in/(E t) = {sc.inner_tension / sc.Y:.3g}"
                   f" > {th['prestrain']:g}: strain not small")
    if sc.is_annulus and not sc.has_drops and sc.ell_bc is not None \
            and sc.ell_bc > th["bendability"] * sc.inner_radius:
        out.append(f"sheet: (B/T_in)^(1/2) / R_in = {sc.ell_bc / sc.inner_radius:.3g} > "
                   f"{th['bendability']:g}: low bendability, TFT does not apply")
    out.extend(_drop_warnings(sc, case, th))
    if sc.has_pressure:
        slope, w0 = pressure_slope_estimate(sc)
        if slope > th["slope"]:
            out.append(f"loads.pressure: estimated plate slope {slope:.2g} rad (w0/t ~ "
                       f"{w0:.3g}) > {th['slope']:g}: slopes not small")
    if not sc.has_drops and not sc.has_pressure and not sc.is_annulus:
        out.append("the case has no load (no drop, loads.pressure = 0, no annulus): "
                   "the sheet stays flat")
    return out


def pressure_slope_estimate(sc: Scene) -> tuple[float, float]:
    """(largest slope, w0/t) of the held plate under the uniform pressure (Roark-type
    estimate :func:`plate_deflection_estimate`, slope ~ 1.54 w0 / R_out)."""
    w0 = plate_deflection_estimate(
        abs(sc.plate_load), sc.nu, 4 * sc.outer_tension * sc.outer_radius ** 2 /
        (sc.young_modulus * sc.thickness ** 3), clamped=sc.slope_bc == "clamped")
    return 1.54 * w0 * sc.thickness / sc.outer_radius, w0


def drop_slope_estimate(sc: Scene, d: Any) -> float:
    """Contact-line slope phi of drop ``d`` from the paper's approximant at its tau_bar
    (bounded below by R/R_out: finite size bounds the ultra-weak regime)."""
    g, R, theta = d.surface_tension, d.radius, math.radians(d.contact_angle)
    tau_bar = sc.outer_tension / (g * g * sc.Y * math.sin(theta) ** 2) ** (1 / 3)
    tau_bar = max(tau_bar, R / sc.outer_radius)
    return phi_coefficient_estimate(tau_bar) * (g * math.sin(theta) / sc.Y) ** (1 / 3)


def model_limit_violations(case: Case) -> list[tuple[str, float, str]]:
    """(key path, estimate, message) where the case is outside the FvK model altogether
    (:data:`MODEL_LIMITS`): the run is refused before computing anything."""
    sc = Scene.from_case(case)
    lim = MODEL_LIMITS["slope"][0]
    out = []
    if sc.has_pressure:
        slope, w0 = pressure_slope_estimate(sc)
        if slope > lim:
            out.append(("loads.pressure", slope,
                        f"loads.pressure = {sc.pressure:.4g} Pa: estimated plate slope "
                        f"{slope:.3g} (w0/t ~ {w0:.3g}) > {lim:g}: far outside the "
                        "small-slope FvK model; lower the pressure"))
    for i, d in enumerate(case.drops):
        phi = drop_slope_estimate(sc, d)
        if phi > lim:
            out.append((f"drops[{i}]", phi, f"drops[{i}]: estimated contact-line slope "
                        f"{phi:.3g} > {lim:g}: far outside the small-slope FvK model "
                        "(gamma/(E t) too large)"))
    return out


def _drop_warnings(sc: Scene, case: Case, th: dict[str, float]) -> list[str]:
    out: list[str] = []
    R_out, R_in = sc.outer_radius, sc.inner_radius
    for i, d in enumerate(case.drops):
        g, R = d.surface_tension, d.radius
        theta = math.radians(d.contact_angle)
        key = f"drops[{i}]"
        if g / sc.Y > th["extensibility"]:
            out.append(f"{key}.surface_tension: gamma/(E t) = {g / sc.Y:.3g} > "
                       f"{th['extensibility']:g}: capillary strain not small")
        ell = math.sqrt(sc.B / g)
        if sc.thickness > th["thin_bc"] * ell:
            out.append(f"sheet.thickness: t/ell_bc = {sc.thickness / ell:.3g} > "
                       f"{th['thin_bc']:g} at {key} (ell_bc = (B/gamma)^(1/2) = {ell:.3g} m):"
                       " thin-plate (FvK) theory is questionable in the bending layer")
        if ell > th["bendability"] * R:
            out.append(f"{key}.radius: ell_bc/R = {ell / R:.3g} > {th['bendability']:g}"
                       f" (epsilon^-1 = {g * R * R / sc.B:.3g} < "
                       f"{th['bendability'] ** -2:g}): bending not negligible")
        phi = drop_slope_estimate(sc, d)
        if phi > th["slope"]:
            out.append(f"{key}: estimated contact-line slope phi ~ {phi:.2g} rad > "
                       f"{th['slope']:g}: slopes not small")
        c = math.hypot(*d.center)
        gaps = [("the sheet edge", R_out - c - R)]
        if R_in is not None:
            gaps.append(("the hole", c - R - R_in))
        gaps += [(f"drops[{j}]", math.dist(d.center, e.center) - R - e.radius)
                 for j, e in enumerate(case.drops) if j != i]
        for what, gap in gaps:
            if ell > th["gap"] * gap:
                out.append(f"{key}.center: ell_bc = {ell:.3g} m is not << the gap "
                           f"{gap:.3g} m to {what} (ratio > {th['gap']:g})")
        if d.contact_angle < th["radians"]:
            out.append(f"{key}.contact_angle: {d.contact_angle:g} deg is tiny: was it "
                       f"given in radians? (the unit is degrees)")
    return out
