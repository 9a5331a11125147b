"""The declared case format: the single source of truth for every case-file key.

Each key is declared once, as a pydantic field made by :func:`key`, with its type, unit,
default, allowed range (``gt``/``ge``/``lt``/``le``), a one-line doc and an optional hint
shown when the range is violated (units mix-ups). The reference documentation
(``fvkfem schema``) and the error messages of the loader are generated from these
declarations; cross-field rules are declared in :data:`RULES` and checked by
:func:`consistency_problems`.

Typing is strict: no silent coercion. ``"1e-3"`` (a quoted string) is not a number;
an unquoted ``1e-3`` is, because the loader parses scalars in the YAML 1.2 core schema.
Integers are accepted where numbers are expected; booleans are not.

Units: SI throughout (m, Pa, N/m); angles in degrees.

Size: the declaration of the whole case format — one section class per YAML section and
the cross-field rules — is kept in one module on purpose: it is the single source of
truth the loader, the messages and the generated reference read.
"""

from __future__ import annotations

import math
import types
from dataclasses import dataclass
from typing import (Annotated, Any, Iterator, Literal, Optional, Union, get_args,
                    get_origin)

from pydantic import BaseModel, ConfigDict, Field, Strict, model_validator
from pydantic.fields import FieldInfo

from fvkfem.errors import InputError

# ----------------------------------------------------------------------------- helpers


def key(default: Any = ..., *, doc: str, unit: str | None = None,
        hint_low: str | None = None, hint_high: str | None = None,
        type_text: str | None = None, range_text: str | None = None,
        **constraints: Any) -> Any:
    """Declare one case key: default (``...`` = required), doc, unit, range, hints.

    ``hint_low`` / ``hint_high`` are appended to the error when the value is below /
    above the declared range (typically a units mix-up); ``type_text`` overrides the
    type shown in the reference; ``range_text`` documents a range enforced inside the
    type (e.g. on one member of a union).
    """
    extra = {"unit": unit, "hint_low": hint_low, "hint_high": hint_high,
             "type_text": type_text, "range_text": range_text}
    extra = {k: v for k, v in extra.items() if v is not None}
    return Field(default, description=doc, json_schema_extra=extra or None, **constraints)


class Section(BaseModel):
    """Base of every section: strict types, unknown keys forbidden, immutable."""

    model_config = ConfigDict(strict=True, extra="forbid", frozen=True,
                              allow_inf_nan=False)


_StrictFloat = Annotated[float, Strict()]
#: ``[x, y]`` in the YAML file (a list), two strict numbers
Point = Annotated[tuple[_StrictFloat, _StrictFloat], Strict(False)]

#: thresholds of the cross-field checks (declared here, shown in the reference)
MAX_THICKNESS_RATIO = 0.1  # thickness < 0.1 * sheet.radius, else not a thin sheet
MAX_PRESTRAIN = 1.0        # outer tension / (E t) < 1 (strain < 100 %)
CENTRE_TOL = 1e-9          # |center| <= CENTRE_TOL * sheet.radius counts as centred
#: the smallest feature (hole and drop radii, gaps between contact lines, hole and edge)
#: is max(thickness, MIN_FEATURE * sheet.radius): plate theory does not describe features
#: thinner than the sheet, and the mesh must grade from the feature to the sheet size
#: (10x the geometry's own tolerance, fvkfem.geometry.shapes._GAP = 1e-6 R_out)
MIN_FEATURE = 1e-5

# ----------------------------------------------------------------------------- sections


class Sheet(Section):
    """The elastic sheet: a disc, or an annulus when ``inner_radius`` is set."""

    radius: float = key(doc="outer radius R_out of the circular sheet", unit="m",
                        gt=0.0, le=1.0,
                        hint_high="give metres (SI): 8 mm is 8.0e-3")
    inner_radius: Optional[float] = key(
        None, doc="inner radius R_in of an annulus (Lame problem); null for a full disc",
        unit="m", gt=0.0, le=1.0, hint_high="give metres (SI): 1 mm is 1.0e-3")
    thickness: float = key(doc="sheet thickness t", unit="m", ge=1e-10, le=0.1,
                           hint_low="thinner than an atom; give metres",
                           hint_high="give metres (SI): 100 nm is 1.0e-7")
    young_modulus: float = key(doc="Young modulus E", unit="Pa", ge=1e3, le=1e13,
                               hint_low="looks like MPa/GPa units; give Pa "
                                        "(1 MPa is 1.0e6, 1 GPa is 1.0e9)",
                               hint_high="stiffer than any solid; give Pa")
    poisson_ratio: float = key(doc="Poisson ratio nu", gt=-1.0, lt=0.5)


class Drop(Section):
    """A sessile drop: its contact line is a circle of ``radius`` around ``center``."""

    radius: float = key(doc="contact-line radius R", unit="m", gt=0.0, le=1.0,
                        hint_high="give metres (SI): 1 mm is 1.0e-3")
    center: Point = key(doc="contact-line centre [x, y]", unit="m",
                        type_text="[x, y] (two numbers)")
    surface_tension: float = key(doc="liquid-vapour surface tension gamma", unit="N/m",
                                 gt=0.0, le=3.0,
                                 hint_high="looks like mN/m; give N/m (water is 0.072)")
    contact_angle: float = key(doc="Young contact angle theta_Y", unit="deg",
                               gt=0.0, lt=180.0)


class ClampedOuter(Section):
    """Outer edge clamped after pre-tensioning: u = (1-nu) T_pre R_out / Y e_r, w = 0."""

    type: Literal["clamped"] = key(doc="clamped (displacement-controlled) outer edge")
    pretension: float = key(doc="isotropic pre-tension T_pre before clamping; 0 = held "
                                "(clamped without pre-tension, e.g. a classical plate)",
                            unit="N/m", ge=0.0)


class LoadOuter(Section):
    """Outer edge under a prescribed radial traction T_edge; w = 0."""

    type: Literal["load"] = key(doc="load-controlled outer edge")
    tension: float = key(doc="radial traction T_edge at the outer edge", unit="N/m",
                         gt=0.0)


class InnerLoad(Section):
    """Inner edge of an annulus under tension T_in (pulling it towards the centre)."""

    type: Literal["load"] = key(doc="load-controlled inner edge (the only kind)")
    tension: float = key(doc="radial traction T_in at the inner edge", unit="N/m",
                         gt=0.0)


Outer = Annotated[Union[ClampedOuter, LoadOuter], Field(discriminator="type")]


class Boundary(Section):
    """Boundary conditions."""

    outer: Outer = key(doc="outer-edge condition: {type: clamped, pretension} or "
                           "{type: load, tension}",
                       type_text="mapping, discriminated by `type`")
    inner: Optional[InnerLoad] = key(None, doc="inner-edge condition; required for an "
                                               "annulus, forbidden otherwise")
    slope: Literal["free", "clamped"] = key("free", doc="slope condition at the outer "
                                                        "edge (clamped: dw/dn = 0)")


class Loads(Section):
    """Loads other than the drops."""

    pressure: float = key(0.0, doc="uniform pressure q on the whole sheet; positive "
                                   "pushes toward -z", unit="Pa")


class Discretization(Section):
    """Finite elements and mesh resolution."""

    element: Literal["morley", "argyris", "hhj"] = key(
        "morley", doc="plate element for w (in-plane u: P2)")
    tolerance: Optional[float] = key(
        None, doc="relative error target of the reported quantities (T_I, T_O, w(0), phi): "
                  "the mesh is sized by the element's calibrated error model to meet it, "
                  "with layers stretched along contact lines, clamped edge and hole "
                  "(validation/mesh_tolerance_calibration; calibrated for hhj and argyris "
                  "at 1e-3, morley at 3e-3 and 1e-2); wrinkled zones keep their elements "
                  "per wavelength; refinement multiplies on top; a full-sheet mesh "
                  "designed from the wrinkled zones does not apply it (the run says so). "
                  "null (default) = the "
                  "fixed sizing rules (isotropic bands at the bending lengths), as before "
                  "the calibration",
        ge=1.0e-5, le=1.0e-2, hint_low="below what the calibration covers (1e-5)",
        hint_high="above what the calibration covers (1e-2, 1 %; for a coarser look use "
                  "refinement < 1)")
    refinement: float = key(1.0, doc="multiplies the mesh resolution of the tolerance "
                                     "(2 = twice as fine)", gt=0.0, le=32.0)
    sector: Union[Literal["none", "auto", "preferred"],
                  Annotated[float, Field(gt=0.0, le=360.0)]] = key(
        "none", doc="cyclic-symmetry sector: none (full disc), auto (one wavelength of the "
                    "linear critical mode at the end of the path), preferred (the "
                    "energetically preferred wrinkle number N*: fvkfem run scans sectors "
                    "360/m as fvkfem scan does, a centred drop or an annulus), or an angle "
                    "that divides 360", unit="deg",
        type_text="none | auto | preferred | number", range_text="0 < angle <= 360",
        union_mode="left_to_right")
    outer_polygon: Literal["inscribed", "equal_area"] = key(
        "inscribed", doc="the outer edge's polygon: inscribed (vertices on the circle "
                         "R_out) or equal_area (the same vertices moved out radially by one "
                         "factor so that the polygon has the circle's area; removes the "
                         "first-order O(h^2) domain error of an axisymmetric state: the "
                         "clamped plate's w(0) error 2.4-2.9x smaller with Argyris and "
                         "11-146x with HHJ at h = R/10..R/28, validation/benchmarks/"
                         "anchor.md); FvK meshes only (the tension-field model's mesh stays "
                         "inscribed)")
    h_contact: Optional[float] = key(None, doc="mesh size at the contact line(s); "
                                               "null = from the physics", unit="m", gt=0.0)
    h_wrinkle: Optional[float] = key(None, doc="mesh size in the wrinkled zone; "
                                               "null = from the physics", unit="m", gt=0.0)
    h_far: Optional[float] = key(None, doc="mesh size far from the drops / at the edge; "
                                           "null = from the physics", unit="m", gt=0.0)
    linear_solver: Literal["auto", "pardiso", "mumps", "splu"] = key(
        "auto", doc="sparse direct solver of the Newton and eigen steps: pardiso (MKL; "
                    "inertia), mumps (python-mumps with the system MUMPS library; inertia) "
                    "or splu (SuperLU; no inertia: no energy descent, eigen shifts from "
                    "estimates); auto = the first installed of pardiso, mumps, splu")


class Continuation(Section):
    """March one parameter from ``start`` to ``stop`` (default: the case's value)."""

    parameter: Literal["bendability", "pretension", "pressure"] = key(
        doc="bendability: epsilon^-1 = T_ref L^2 / B, B varied (gamma R^2 / B with "
            "drops, T_in R_in^2 / B for an annulus); pretension: the outer tension "
            "(T_pre or T_edge); pressure: loads.pressure. pretension and pressure are "
            "followed by pseudo-arclength (folds are passed and reported)")
    start: float = key(doc="initial value, in the parameter's unit (epsilon^-1: 1; "
                           "pretension: N/m; pressure: Pa)")
    stop: Optional[float] = key(None, doc="final value; null = the case's physical value. "
                                          "A pretension or pressure path is evaluated at "
                                          "stop (the result is the state there)")
    spacing: Literal["auto", "log", "linear"] = key(
        "auto", doc="step spacing; auto = log for bendability, linear otherwise")
    initial_steps: int = key(10, doc="number of steps the first step size assumes "
                                     "(adaptive afterwards)", ge=1, le=10000)
    max_steps: int = key(200, doc="give up after this many steps", ge=1, le=100000)


class Model(Section):
    """Which model / analysis to run."""

    axisymmetric: bool = key(False, doc="true: use the 1D axisymmetric FvK solver "
                                        "(needs an axisymmetric geometry)")
    stability: bool = key(True, doc="compute the lowest eigenvalues of the tangent "
                                    "stiffness along the path (detects wrinkling)")
    tension_field: bool = key(False, doc="true: run the relaxed (tension-field) membrane "
                                         "instead of the FvK plate: no bending, the "
                                         "eps -> 0 limit (taut / wrinkled / slack "
                                         "regions, tension rays, per drop T_I, T_O, phi "
                                         "and the wrinkled zone)")
    initial_state: Literal["auto", "tension_field"] = key(
        "auto", doc="auto: Newton from the projected 1D axisymmetric solution (one centred "
                    "drop) or the flat pre-strained sheet; tension_field: one wrinkled state "
                    "at the case's values without a path: the scene's 2D tension-field "
                    "solution with wrinkles N = round(1.1 N_CM) about each drop (amplitude "
                    "from its slack strain), relaxed by energy descent to a stable state: "
                    "the one in whose basin the seed lies, not the one a slow increase of "
                    "the bendability would select (fvkfem.workflow.seed)")


class Output(Section):
    """What to write besides summary.json."""

    fields: bool = key(True, doc="write the fields (VTU/XDMF for ParaView)")
    pictures: bool = key(True, doc="write plots and 3D renders")
    exaggeration: Optional[float] = key(None, doc="vertical exaggeration of the 3D "
                                                  "renders; null = automatic",
                                        gt=0.0, le=1e9)
    format: Literal["vtu", "xdmf"] = key("vtu", doc="field file format")


# ----------------------------------------------------------------------------- the case


class Case(Section):
    """A fvkfem case: one sheet, its drops, boundary conditions, loads and numerics."""

    name: str = key(doc="case name (used for output files)", min_length=1,
                    max_length=80, pattern=r"^[A-Za-z0-9][A-Za-z0-9_.+-]*$",
                    type_text="string of letters, digits, _ . + -")
    sheet: Sheet = key(doc="the elastic sheet")
    drops: list[Drop] = key([], doc="zero or more drops", max_length=100,
                            type_text="list of drop mappings")
    boundary: Boundary = key(doc="boundary conditions")
    loads: Loads = key(Loads(), doc="uniform loads")
    discretization: Discretization = key(Discretization(), doc="elements and mesh")
    continuation: Optional[Continuation] = key(None, doc="optional parameter "
                                                         "continuation; every converged "
                                                         "step is checkpointed (fvkfem run "
                                                         "--resume continues an "
                                                         "interrupted run)")
    model: Model = key(Model(), doc="model and analyses")
    output: Output = key(Output(), doc="outputs")

    @model_validator(mode="after")
    def _consistent(self) -> "Case":
        problems = consistency_problems(self)
        if problems:
            raise CaseError(problems)
        return self

    # ---- derived facts used by several layers (pure, cheap)
    @property
    def is_annulus(self) -> bool:
        return self.sheet.inner_radius is not None

    @property
    def outer_tension(self) -> float:
        """T_pre (clamped) or T_edge (load) [N/m]."""
        o = self.boundary.outer
        return o.pretension if isinstance(o, ClampedOuter) else o.tension

    @property
    def is_axisymmetric(self) -> bool:
        """Geometry and loads invariant under rotation: no drop or one centred drop."""
        return _axisymmetric(self.sheet, self.drops)


def _axisymmetric(sheet: Sheet, drops: list[Drop]) -> bool:
    if len(drops) > 1:
        return False
    return all(math.hypot(*d.center) <= CENTRE_TOL * sheet.radius for d in drops)


# ----------------------------------------------------------------------------- problems


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a case: key path, value given, what is allowed."""

    path: str
    value: Any
    allowed: str
    note: str = ""

    def __str__(self) -> str:
        text = f"{self.path}: got {show_value(self.value)}; allowed: {self.allowed}"
        return f"{text} ({self.note})" if self.note else text


_MISSING = object()


def show_value(value: Any, limit: int = 60) -> str:
    """A short, typed rendering of a user value for messages."""
    if value is _MISSING:
        return "nothing (key missing)"
    if isinstance(value, (dict, list, tuple)) and len(repr(value)) > limit:
        kind = "mapping" if isinstance(value, dict) else "list"
        return f"a {kind} of {len(value)} items"
    text = repr(value)
    if isinstance(value, float) and len(text) > 12:
        text = f"{value:.6g}"
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    if isinstance(value, str):
        return f"{text} (a string)"
    if isinstance(value, bool):
        return f"{text} (a boolean)"
    return text


MISSING = _MISSING


class CaseError(InputError):
    """Invalid case: carries every :class:`Problem` found; the message lists them all.

    ``path``, ``value`` and ``allowed`` are those of the first problem.
    """

    def __init__(self, problems: list[Problem], source: str | None = None):
        self.problems = list(problems)
        self.source = source
        first = self.problems[0]
        where = f"invalid case {source}" if source else "invalid case"
        n = len(self.problems)
        head = f"{where} ({n} problem{'s' if n > 1 else ''}):"
        message = "\n  ".join([head] + [str(p) for p in self.problems])
        super().__init__(message, path=first.path, value=first.value,
                         allowed=first.allowed)

    def with_source(self, source: str) -> "CaseError":
        return CaseError(self.problems, source)


#: the cross-field rules, (key path, rule) — checked by consistency_problems
RULES: list[tuple[str, str]] = [
    ("sheet.thickness", f"thickness < {MAX_THICKNESS_RATIO:g} * sheet.radius "
                        "(a thin sheet; larger usually means mixed-up units)"),
    ("sheet.inner_radius", "inner_radius < radius; inner_radius >= the smallest "
                           "feature"),
    ("boundary.inner", "given if and only if sheet.inner_radius is set (annulus)"),
    ("boundary.outer", f"outer tension < {MAX_PRESTRAIN:g} * E t (strain < 100 %)"),
    ("(smallest feature)", f"max(sheet.thickness, {MIN_FEATURE:g} * sheet.radius): "
                           "plate theory does not describe features thinner than the "
                           "sheet, and the mesh must fit between two curves"),
    ("drops[i].radius", ">= the smallest feature"),
    ("drops[i].center", "sheet.radius - (|center| + radius) >= the smallest feature: "
                        "the contact line lies inside the sheet, clear of the edge"),
    ("drops[i].center", "annulus: |center| - radius - sheet.inner_radius >= the "
                        "smallest feature: the drop does not overlap the hole"),
    ("drops[j].center", "drops do not overlap: |c_i - c_j| - (R_i + R_j) >= the "
                        "smallest feature"),
    ("discretization.sector", "an angle must divide 360, be < 360 (the full disc is "
                              "none) and needs an axisymmetric geometry (no drop or one "
                              "centred drop)"),
    ("discretization.sector", "preferred needs one centred drop, or an annulus without "
                              "drops, and the 2D FvK model (not model.axisymmetric or "
                              "model.tension_field)"),
    ("discretization.sector", "an angle or preferred needs element morley in the 2D FvK "
                              "model (cyclic sectors exist for Morley only; auto that "
                              "resolves to a sector with argyris or hhj is refused before "
                              "meshing)"),
    ("discretization.h_*", "mesh sizes < sheet.radius"),
    ("model.axisymmetric", "true needs an axisymmetric geometry (no drop or one drop "
                           f"centred within {CENTRE_TOL:g} R_out)"),
    ("model.tension_field", "not together with model.axisymmetric (two different models) "
                            "nor with a continuation (the tension field has no bending "
                            "to continue in)"),
    ("model.initial_state", "tension_field needs at least one drop on a disc (no hole), "
                            "the 2D FvK model "
                            "(not model.axisymmetric or model.tension_field), the full "
                            "sheet (sector none), element morley or argyris (an energy to "
                            "descend), a linear solver with inertia (not splu) and no "
                            "continuation (it is one state at the case's values)"),
    ("continuation.parameter", "bendability needs a drop or an annulus (a tension to "
                               "compare B with)"),
    ("continuation.start", "differs from stop; > 0 for log spacing and for the "
                           "bendability; > 0 for the pretension of a load-controlled edge"),
    ("continuation.stop", "needed when the case's value is 0 (pressure)"),
]


def consistency_problems(case: Case) -> list[Problem]:
    """Every violated cross-field rule of :data:`RULES` (empty when consistent)."""
    out: list[Problem] = []
    s, b = case.sheet, case.boundary
    R_out, R_in = s.radius, s.inner_radius
    Y = s.young_modulus * s.thickness

    if s.thickness >= MAX_THICKNESS_RATIO * R_out:
        out.append(Problem("sheet.thickness", s.thickness,
                           f"< {MAX_THICKNESS_RATIO:g} * sheet.radius = "
                           f"{MAX_THICKNESS_RATIO * R_out:.4g} m",
                           "not a thin sheet: check the units (metres)"))
    feature = min_feature(s)
    why = (f"the smallest feature max(thickness, {MIN_FEATURE:g} * sheet.radius) = "
           f"{feature:.3g} m")
    if R_in is not None and R_in >= R_out:
        out.append(Problem("sheet.inner_radius", R_in,
                           f"< sheet.radius = {R_out:.4g} m"))
    elif R_in is not None and R_in < feature:
        out.append(Problem("sheet.inner_radius", R_in, f">= {why}",
                           "a vanishing hole: use a disc (inner_radius: null)"))
    if R_in is not None and b.inner is None:
        out.append(Problem("boundary.inner", MISSING, "{type: load, tension: T_in} "
                           "(required for an annulus: sheet.inner_radius is set)"))
    if R_in is None and b.inner is not None:
        out.append(Problem("boundary.inner", b.inner.model_dump(),
                           "absent (or null) unless sheet.inner_radius is set (annulus)"))
    T = case.outer_tension
    tkey = "pretension" if isinstance(b.outer, ClampedOuter) else "tension"
    if T >= MAX_PRESTRAIN * Y:
        out.append(Problem(f"boundary.outer.{tkey}", T,
                           f"< E t = {Y:.4g} N/m (strain < 100 %)",
                           "check the units: N/m"))

    for i, d in enumerate(case.drops):
        c = math.hypot(*d.center)
        if d.radius < feature:
            out.append(Problem(f"drops[{i}].radius", d.radius, f">= {why}"))
        edge_gap = R_out - (c + d.radius)
        if edge_gap < feature:
            out.append(Problem(f"drops[{i}].center", list(d.center),
                               f"sheet.radius - (|center| + radius) >= {why} (here "
                               f"{edge_gap:.4g} m)",
                               "the contact line must lie inside the sheet, clear of "
                               "the edge"))
        if R_in is not None and c - d.radius - R_in < feature:
            out.append(Problem(f"drops[{i}].center", list(d.center),
                               f"|center| - radius - sheet.inner_radius >= {why} (here "
                               f"{c - d.radius - R_in:.4g} m)",
                               "the drop must not overlap the hole"))
        for j in range(i):
            e = case.drops[j]
            gap = math.dist(d.center, e.center) - (d.radius + e.radius)
            if gap < feature:
                out.append(Problem(f"drops[{i}].center", list(d.center),
                                   f"a gap to drops[{j}] (distance of the centres minus "
                                   f"the sum of the radii) >= {why} (here {gap:.4g} m)",
                                   "drops must not overlap or touch"))

    disc = case.discretization
    axi = case.is_axisymmetric
    if isinstance(disc.sector, float):
        n = 360.0 / disc.sector
        if abs(n - round(n)) > 1e-9 * n:
            out.append(Problem("discretization.sector", disc.sector,
                               "an angle that divides 360 (e.g. 360, 180, 90, 45, 30)"))
        if disc.sector == 360.0:
            out.append(Problem("discretization.sector", disc.sector,
                               "an angle < 360 that divides 360, or none (the full disc)"))
        elif not axi:
            out.append(Problem("discretization.sector", disc.sector,
                               "none or auto: a sector needs no drop or one centred "
                               "drop"))
    if disc.element != "morley" and disc.sector not in ("none", "auto") and not (
            case.model.tension_field or case.model.axisymmetric):    # 2D FvK sectors
        out.append(Problem("discretization.sector", disc.sector,
                           f"none or auto with element {disc.element} (cyclic sectors are "
                           "implemented for the Morley element only; or element: morley)"))
    if disc.sector == "preferred":
        scan_geometry = axi and (len(case.drops) == 1 or (not case.drops and R_in is not None))
        if not scan_geometry:
            out.append(Problem("discretization.sector", "preferred",
                               "none, auto or an angle: preferred (a scan over sectors) "
                               "needs one centred drop, or an annulus without drops"))
        elif case.model.axisymmetric or case.model.tension_field:
            out.append(Problem("discretization.sector", "preferred",
                               "none or auto with model.axisymmetric / model.tension_field "
                               "(preferred scans 2D FvK sectors)"))
    for h in ("h_contact", "h_wrinkle", "h_far"):
        v = getattr(disc, h)
        if v is not None and v >= R_out:
            out.append(Problem(f"discretization.{h}", v,
                               f"< sheet.radius = {R_out:.4g} m"))

    if case.model.tension_field and case.model.axisymmetric:
        out.append(Problem("model.tension_field", True,
                           "false when model.axisymmetric is true (choose one model)"))
    if case.model.tension_field and case.continuation is not None:
        out.append(Problem("model.tension_field", True,
                           "false with a continuation section (the tension-field model has "
                           "no path to follow)"))
    if case.model.axisymmetric and not axi:
        out.append(Problem("model.axisymmetric", True,
                           "false: the geometry is not axisymmetric (more than one drop"
                           " or an off-centre drop)"))

    if case.model.initial_state == "tension_field":
        out.extend(_seed_problems(case))
    cont = case.continuation
    if cont is not None:
        out.extend(_continuation_problems(case, cont))
    return out


def _seed_problems(case: Case) -> list[Problem]:
    """``model.initial_state: tension_field`` (:mod:`fvkfem.workflow.seed`)."""
    m, disc = case.model, case.discretization
    ts = "model.initial_state"
    checks = [
        (not case.drops, "auto without drops (the seed's wrinkles are placed about drops)"),
        (case.is_annulus, "auto on an annulus (the seed places wrinkles about drops only, "
                          "not about the hole's own wrinkled zone)"),
        (m.axisymmetric or m.tension_field, "auto with model.axisymmetric or "
                                            "model.tension_field (the seed starts the 2D "
                                            "FvK model)"),
        (disc.sector != "none", f"auto with discretization.sector {disc.sector!r} (the seed "
                                "is a full-sheet state; or sector: none)"),
        (disc.element == "hhj", "auto with element hhj (the energy descent needs an energy, "
                                "HHJ is a saddle-point form; or element: morley | argyris)"),
        (disc.linear_solver == "splu", "auto with linear_solver splu (the energy descent "
                                       "needs a solver with inertia: auto, pardiso, mumps)"),
        (case.continuation is not None, "auto with a continuation section (the seeded "
                                        "state is one state at the case's values; remove "
                                        "continuation, or follow the path from auto)"),
    ]
    return [Problem(ts, "tension_field", allowed) for bad, allowed in checks if bad]


def min_feature(sheet: Sheet) -> float:
    """The smallest admissible feature [m]: max(thickness, MIN_FEATURE * radius)."""
    return max(sheet.thickness, MIN_FEATURE * sheet.radius)


def _continuation_problems(case: Case, cont: Continuation) -> list[Problem]:
    out: list[Problem] = []
    p = cont.parameter
    if p == "bendability" and not case.drops and not case.is_annulus:
        out.append(Problem("continuation.parameter", p,
                           "pretension or pressure: bendability needs a drop or an "
                           "annulus"))
        return out
    physical = {"pressure": case.loads.pressure, "pretension": case.outer_tension,
                "bendability": None}[p]
    stop = cont.stop if cont.stop is not None else physical
    if p == "pressure" and cont.stop is None and physical == 0.0:
        out.append(Problem("continuation.stop", None,
                           "a value: loads.pressure is 0, so there is nothing to reach"))
    log = cont.spacing == "log" or (cont.spacing == "auto" and p == "bendability")
    if (log or p == "bendability") and cont.start <= 0.0:
        out.append(Problem("continuation.start", cont.start,
                           "> 0 (log spacing / bendability)"))
    if log and stop is not None and stop <= 0.0:
        out.append(Problem("continuation.stop", stop, "> 0 (log spacing)"))
    if p == "pretension" and isinstance(case.boundary.outer, LoadOuter) \
            and cont.start <= 0.0:
        out.append(Problem("continuation.start", cont.start,
                           "> 0: a load-controlled edge needs a positive tension"))
    if p == "pretension" and cont.start < 0.0:
        out.append(Problem("continuation.start", cont.start, ">= 0 N/m"))
    if stop is not None and cont.start == stop:
        out.append(Problem("continuation.start", cont.start,
                           f"a value different from stop = {stop:g}"))
    return out


# ----------------------------------------------------------------------------- reference
# Introspection of the declarations above: used by the loader's messages and by the
# generated reference (fvkfem schema). Nothing here restates a key.


def field_extra(field: FieldInfo) -> dict[str, Any]:
    """The ``key()`` extras of a field (unit, hints, type_text, range_text)."""
    extra = field.json_schema_extra
    return dict(extra) if isinstance(extra, dict) else {}


def inner_models(annotation: Any) -> list[type[BaseModel]]:
    """Section models reachable through Optional / Union / list / Annotated."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    out: list[type[BaseModel]] = []
    for arg in get_args(annotation):
        out.extend(inner_models(arg))
    return out


def type_text(annotation: Any) -> str:
    """Human-readable type of an annotation."""
    origin = get_origin(annotation)
    if origin is Annotated:
        return type_text(get_args(annotation)[0])
    if origin is Literal:
        return " | ".join(str(a) for a in get_args(annotation))
    if origin in (Union, types.UnionType):
        return " | ".join(type_text(a) for a in get_args(annotation))
    if origin is list:
        return f"list of {type_text(get_args(annotation)[0])}"
    if origin is tuple:
        return "[" + ", ".join(type_text(a) for a in get_args(annotation)) + "]"
    if annotation is type(None):
        return "null"
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return "mapping"
    return {float: "number", int: "integer", bool: "true | false",
            str: "string"}.get(annotation, str(annotation))


def field_type_text(field: FieldInfo) -> str:
    return field_extra(field).get("type_text") or type_text(field.annotation)


def range_text(field: FieldInfo, name: str = "value") -> str:
    """The declared range, e.g. ``0 < thickness <= 0.1``; '' when unbounded."""
    extra = field_extra(field)
    if "range_text" in extra:
        return extra["range_text"]
    c: dict[str, Any] = {}
    for m in field.metadata:
        for attr in ("gt", "ge", "lt", "le", "min_length", "max_length", "pattern"):
            if getattr(m, attr, None) is not None:
                c[attr] = getattr(m, attr)
    lo = f"{c['gt']:g} < " if "gt" in c else f"{c['ge']:g} <= " if "ge" in c else ""
    hi = f" < {c['lt']:g}" if "lt" in c else f" <= {c['le']:g}" if "le" in c else ""
    parts = [f"{lo}{name}{hi}"] if (lo or hi) else []
    if "max_length" in c:
        parts.append(f"length {c.get('min_length', 0)}..{c['max_length']}")
    if "pattern" in c:
        parts.append(f"matching {c['pattern']}")
    return "; ".join(parts)


def allowed_text(field: FieldInfo, name: str | None = None) -> str:
    """What a key accepts: type, range and unit, from its declaration."""
    extra = field_extra(field)
    parts = [field_type_text(field)]
    rng = range_text(field, name or "value")
    if rng:
        parts.append(rng)
    text = ", ".join(parts)
    if extra.get("unit"):
        text += f" [{extra['unit']}]"
    subs = inner_models(field.annotation)
    if len(subs) == 1:
        text += " with keys " + ", ".join(subs[0].model_fields)
    return text


def default_text(field: FieldInfo) -> str:
    if field.is_required():
        return "required"
    d = field.default
    if d is None:
        return "null"
    if isinstance(d, BaseModel):
        return "see the keys below"
    if isinstance(d, bool):
        return "true" if d else "false"
    if isinstance(d, float):
        return f"{d:g}"
    return str(d) if not isinstance(d, list) else repr(d)


@dataclass(frozen=True)
class KeyDecl:
    """One declared key as the reference shows it."""

    path: str          # e.g. "boundary.outer.pretension", "drops[].radius"
    type: str
    unit: str
    default: str
    range: str
    doc: str
    when: str = ""     # e.g. "type: clamped" for a discriminated-union member
    is_section: bool = False
    hint_low: str = ""   # shown when the value is below the range (units mix-up)
    hint_high: str = ""  # shown when the value is above the range


def iter_keys(model: type[BaseModel] = Case, prefix: str = "",
              when: str = "") -> Iterator[KeyDecl]:
    """Every declared key, depth first, in declaration order."""
    for name, field in model.model_fields.items():
        path = f"{prefix}.{name}" if prefix else name
        subs = inner_models(field.annotation)
        is_list = get_origin(field.annotation) is list
        extra = field_extra(field)
        yield KeyDecl(path, field_type_text(field), extra.get("unit", ""),
                      default_text(field), range_text(field, name),
                      field.description or "", when, bool(subs),
                      extra.get("hint_low", ""), extra.get("hint_high", ""))
        child = f"{path}[]" if is_list else path
        if len(subs) == 1:
            yield from iter_keys(subs[0], child, when)
        else:
            for sub in subs:
                tag = get_args(sub.model_fields["type"].annotation)[0]
                yield from iter_keys(sub, child, f"type: {tag}")
