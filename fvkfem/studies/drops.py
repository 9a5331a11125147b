"""Two equal drops against their separation: the interaction of wrinkled zones (issue 17,
item 3; paper §4.2.2).

Two equal drops of radius R, centres at (±d/2, 0), on a clamped sheet of radius R_out
under the pretension T_pre (the scene of ``cases/two_drops.yaml``, d varied). For each
separation d the 2D tension-field solution of the scene
(:func:`fvkfem.workflow.tension_field.solve_tension_field_2d`, the ε → 0 limit, about a
minute) gives per drop T_I, T_O and the wrinkled zone L_I, L_O (mean over directions);
the two drops are mirror images, so their mean is reported and their difference is the
discretisation's asymmetry.

Single-drop values, which the pair must approach when d ≫ R (every drop far from the
other): one drop centred on the same sheet, by two methods — the axisymmetric
leading-order theory (:func:`fvkfem.theory.finite_size.predict`, closed-form tension
field) and the same 2D tension-field solver (so the solver's own discretisation error
cancels in the comparison); and one drop alone at the same place (d/2, 0) of the same
sheet (2D tension field), which leaves out what is not drop-drop interaction (a drop
off the centre of a clamped sheet, nearer its edge, and two drops relaxing one sheet's
pretension: ~3 % in L_O at d = 12 R on R_out = 16 R).

:func:`tension_field_interaction` returns an :class:`InteractionTable`; its picture is
:func:`interaction_picture`. The FvK full-sheet runs for the wrinkle number N
against d are the validation case ``drops_interaction``
(:mod:`fvkfem.validation.checks_interaction`).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import Any, Sequence

from fvkfem.case.loader import parse_case
from fvkfem.case.scene import Scene
from fvkfem.io.drop_plots import plot_interaction
from fvkfem.numerics.context import SolverContext
from fvkfem.theory.finite_size import SheetDrop, predict
from fvkfem.workflow.tension_field import solve_tension_field_2d

#: the drops' scene (SI), as cases/two_drops.yaml but on a larger sheet so that d = 12 R
#: keeps both zones > 5 R from the clamped edge
BASE: dict[str, Any] = {
    "name": "two_drops_separation",
    "sheet": {"radius": 16.0e-3, "thickness": 3.3e-6, "young_modulus": 2.2e7,
              "poisson_ratio": 0.3},
    "drops": [],
    "boundary": {"outer": {"type": "clamped", "pretension": 0.0506}, "slope": "free"},
    "discretization": {"element": "morley", "sector": "none"},
    "model": {"axisymmetric": False, "tension_field": True},
}
DROP: dict[str, Any] = {"radius": 1.0e-3, "surface_tension": 0.072, "contact_angle": 90.0}
#: separations d / R of the study (issue 17: tending to single-drop values at >= 8 R)
SEPARATIONS = (2.5, 3.0, 4.0, 6.0, 8.0, 12.0)


def scene_at(separation: float | None, base: dict[str, Any] = BASE, *,
             alone: bool = False, drop: dict[str, Any] = DROP) -> Scene:
    """The scene with two drops ``drop`` at centres (±d/2, 0), d = ``separation`` x R;
    with ``alone`` only the one at (d/2, 0); one centred drop for ``separation`` None."""
    data = copy.deepcopy(base)
    R = float(drop["radius"])
    if separation is None:
        data["drops"] = [dict(drop, center=[0.0, 0.0])]
    elif alone:
        data["drops"] = [dict(drop, center=[0.5 * separation * R, 0.0])]
    else:
        if not separation > 2.0:
            raise ValueError(f"separation d/R = {separation!r}: the contact lines overlap "
                             "(need d/R > 2)")
        h = 0.5 * separation * R
        data["drops"] = [dict(drop, center=[-h, 0.0]), dict(drop, center=[h, 0.0])]
    return Scene.from_case(parse_case(data, source=f"two drops d/R = {separation}"))


@dataclass
class InteractionRow:
    """One separation: per-drop mean values (SI) and the drops' relative asymmetry."""

    separation: float                   # d / R
    T_I: float
    T_O: float
    L_I: float | None
    L_O: float | None
    asymmetry: float                    # max relative difference of T_I, L_I, L_O
    dofs: int
    #: one drop alone at the same place (d/2, 0) on the same sheet: T_I, T_O, L_I, L_O
    alone: dict[str, float | None] = field(default_factory=dict)
    #: the same lone drop with the pretension raised by the other drop's far field
    #: ΔA = T∞ − T_pre (:func:`background_rise`): T_I, T_O, L_I, L_O
    alone_loaded: dict[str, float | None] = field(default_factory=dict)


@dataclass
class InteractionTable:
    rows: list[InteractionRow]
    single_tension_field: dict[str, float]   # centred drop, same 2D solver
    single_theory: dict[str, float]          # centred drop, axisymmetric TFT
    refinement: float
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {"rows": [r.__dict__ for r in self.rows],
                "single_tension_field": self.single_tension_field,
                "single_theory": self.single_theory, "refinement": self.refinement,
                "notes": list(self.notes)}


def _per_drop(tf: Any) -> list[dict[str, float | None]]:
    out = []
    for d in tf.to_dict()["drops"]:
        z = d.get("wrinkled_zone") or {}
        out.append({"T_I": d["T_I"], "T_O": d["T_O"], "L_I": z.get("L_I"),
                    "L_O": z.get("L_O")})
    return out


def _rel(a: float | None, b: float | None) -> float:
    if a is None or b is None:
        return math.inf if (a is None) != (b is None) else 0.0
    return abs(a - b) / max(abs(b), 1e-300)


def single_drop_theory(scene: Scene) -> dict[str, float]:
    """The axisymmetric leading-order tension field of one centred drop on ``scene``'s
    sheet (SI)."""
    p = predict(_sheet_drop(scene), T_pre=scene.outer_tension).to_dict()
    return {k: p[k] for k in ("T_I", "T_O", "L_I", "L_O", "tau_bar_inf")}


def _sheet_drop(scene: Scene) -> SheetDrop:
    """The axisymmetric theory's description of ``scene``'s first drop, centred on its
    sheet."""
    d = scene.drops[0]
    return SheetDrop(scene.young_modulus, scene.thickness, scene.nu, d.gamma,
                     d.contact_angle, R=d.radius, R_out=scene.outer_radius)


def background_rise(scene: Scene) -> float:
    """ΔA = T∞ − T_pre [N/m]: how much one drop centred on ``scene``'s clamped sheet
    raises the sheet's far-field tension (axisymmetric leading order).

    Outside its wrinkled zone a drop's stress is the Lamé field σ_rr = A + B/r²,
    σ_θθ = A − B/r², whose isotropic part (σ_rr + σ_θθ)/2 = A is uniform: a second drop
    anywhere on the sheet sits in a background raised from T_pre to T_pre + ΔA (the
    deviatoric B/r² part averages out around it to first order). On a clamped sheet this
    does not fade with the separation d, only with R/R_out.
    """
    p = predict(_sheet_drop(scene), T_pre=scene.outer_tension)
    return float(p.T_inf) - float(scene.outer_tension)


def tension_field_interaction(separations: Sequence[float] = SEPARATIONS, *,
                              refinement: float = 0.5, base: dict[str, Any] = BASE,
                              drop: dict[str, Any] = DROP,
                              ctx: SolverContext | None = None) -> InteractionTable:
    """T_I, T_O, L_I, L_O of two equal drops ``drop`` on the sheet of ``base`` against
    d / R (module docstring)."""
    ctx = ctx or SolverContext()

    def solve(scene: Scene):
        return solve_tension_field_2d(scene, refinement=refinement, ctx=ctx,
                                      sensitivity=False, keep_fields=False)

    one = scene_at(None, base, drop=drop)
    single = _per_drop(solve(one))[0]
    loaded = copy.deepcopy(base)
    outer = loaded["boundary"]["outer"]
    outer["pretension"] = float(outer["pretension"]) + background_rise(one)
    rows = []
    for s in separations:
        tf = solve(scene_at(s, base, drop=drop))
        a, b = _per_drop(tf)
        mean = {k: (None if a[k] is None or b[k] is None else 0.5 * (a[k] + b[k]))
                for k in a}
        rows.append(InteractionRow(
            float(s), mean["T_I"], mean["T_O"], mean["L_I"], mean["L_O"],
            max(_rel(a[k], b[k]) for k in ("T_I", "L_I", "L_O")), tf.dofs,
            alone=_per_drop(solve(scene_at(s, base, alone=True, drop=drop)))[0],
            alone_loaded=_per_drop(solve(scene_at(s, loaded, alone=True, drop=drop)))[0]))
    return InteractionTable(rows, single, single_drop_theory(one), refinement,
                            notes=["per-drop values are the mean of the two mirror-image "
                                   "drops; L_I, L_O the mean over directions of the "
                                   "tension field's zone (e2 + nu e1 < 0)"])


def interaction_picture(table: InteractionTable, png: Any) -> Any:
    """``png``: T_I, L_I and L_O of the pair against d/R with the single-drop values
    (centred: both methods; alone at the same place)."""
    d = [r.separation for r in table.rows]
    series = {"T_I": [r.T_I for r in table.rows], "L_I": [r.L_I for r in table.rows],
              "L_O": [r.L_O for r in table.rows]}
    alone = {k: [r.alone.get(k) for r in table.rows] for k in series}
    return plot_interaction(png, d, series,
                            {"2D tension field": table.single_tension_field,
                             "axisymmetric theory": table.single_theory},
                            alone=alone,
                            title="two equal drops against their separation: tension-field "
                                  f"T_I and wrinkled zone (refinement {table.refinement:g})")
