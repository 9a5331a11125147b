"""The reference phase: what theory predicts for a scene, before any 2D computation.

* per drop: the leading-order / tension-field theory of an isolated drop with that
  drop's γ, θ, R on the same sheet (:func:`fvkfem.theory.finite_size.predict`), its
  wrinkled zone L_I, L_O (problem units, about the drop's centre);
* the Lamé annulus: the finite-R_out tension-field extent (closed form);
* the 1D axisymmetric full FvK solution with bending (a single centred drop, or a
  plate) and its per-m Fourier stability (``model.stability``);
* where there is no axisymmetric theory (several drops, an off-centre drop) and some
  drop is below the membrane onset: the 2D tension-field solution of the same scene
  (:func:`tension_field_reference`: the relaxed membrane, ε → 0, about a minute), whose
  per-drop T_I, T_O, φ and wrinkled zones are the references of the FvK run
  (``errors.vs_tension_field_2d`` of its summary) and from which its mesh is designed
  (:mod:`fvkfem.workflow.tft_mesh`); each drop's zone (L_I, L_O) is then the tension
  field's, the isolated-drop theory staying in ``theory``.

The 1D solutions are kept in :class:`AxisymSolutions`, one per (field, value), so a run
computes each 1D state once: the reference, the initial state of a path at its start
value and the axisymmetric state at the end of a wrinkled path are looked up there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from fvkfem.analysis.axisymmetric import axisym_problem, base_state, scan_modes
from fvkfem.case.scene import Scene
from fvkfem.errors import FvkError, ModelValidityError
from fvkfem.numerics.context import SolverContext
from fvkfem.theory.axisym_fvk import AxisymSolution, solve_axisym_fvk
from fvkfem.theory.closed_forms import lame_tension_field
from fvkfem.theory.finite_size import SheetDrop, predict
from fvkfem.theory.leading_order import universal_constants

from .tension_field import solve_tension_field_2d

#: design.md / prototype estimate of the wrinkle number far from threshold: N ≈ 7 (R/ℓ_bc)^{1/2}
WRINKLE_PREFACTOR = 7.0


class AxisymSolutions:
    """The 1D full FvK solutions of a scene, computed once per (field, value)."""

    def __init__(self, scene: Scene, ctx: SolverContext):
        self.scene, self.ctx = scene, ctx
        self._memo: dict[tuple, AxisymSolution] = {}

    def at(self, field_name: str | None = None, value: float | None = None) -> AxisymSolution:
        """The 1D solution of the scene, with ``field_name`` of the 1D problem set to
        ``value`` (``bending_modulus``, ``q``, ``T_pre``, ``T_edge``; None: the scene as
        it is)."""
        key = (field_name, None if value is None else float(value))
        if key not in self._memo:
            with self.ctx.timed("solve_1d"):
                if field_name is None:
                    problem = axisym_problem(self.scene)
                elif field_name == "bending_modulus":
                    problem = axisym_problem(self.scene, bending_modulus=value)
                else:
                    problem = axisym_problem(self.scene).with_(**{field_name: value})
                self._memo[key] = solve_axisym_fvk(problem)
        return self._memo[key]


@dataclass
class DropReference:
    """The isolated-drop theory of one drop: its wrinkled zone (problem units, about the
    drop's centre; None if unwrinkled) and the theory's numbers (SI)."""

    index: int
    theory: dict[str, Any] = field(default_factory=dict)
    L_I: float | None = None
    L_O: float | None = None
    zone_source: str = "isolated-drop theory (fvkfem.theory.finite_size.predict)"


@dataclass
class Reference:
    """Reference predictions for a scene, gathered before any 2D computation.

    The top-level ``L_I``, ``L_O``, ``theory["leading_order"]`` are the first drop's
    (the contract's summary keys); ``drops`` has every drop's own.
    """

    theory: dict[str, Any] = field(default_factory=dict)
    diagnostics: list[str] = field(default_factory=list)
    L_I: float | None = None      # problem units, None if unwrinkled
    L_O: float | None = None
    N_expected: float | None = None
    critical_m: int | None = None  # from the 1D Fourier stability of the axisymmetric state
    axisym: AxisymSolution | None = None   # the 1D full FvK state of the scene
    drops: list[DropReference] = field(default_factory=list)
    solutions: AxisymSolutions | None = None
    #: the 2D tension-field solution of the scene (``TensionField2D.to_dict()``, SI) where
    #: it is the reference (:func:`needs_tension_field_reference`), else None
    tension_field_2d: dict[str, Any] | None = None
    tension_field_state: Any = None     # the TensionField2D itself (pictures), this run only

    def zone(self, index: int = 0) -> tuple[float | None, float | None]:
        """Predicted wrinkled zone (L_I, L_O) about drop ``index`` (or the annulus)."""
        if self.drops:
            d = self.drops[index]
            return d.L_I, d.L_O
        return self.L_I, self.L_O


def _tension_field_zones(scene: Scene, ctx: SolverContext, ref: Reference,
                         refinement: float | None) -> None:
    """Solve the scene's tension field and make it each drop's zone reference."""
    try:
        d, tf = tension_field_reference(scene, ctx, refinement)
    except FvkError as exc:
        ref.diagnostics.append(f"2D tension-field reference failed: {exc}; the isolated-"
                               "drop theory stays the reference")
        return
    ref.tension_field_2d, ref.tension_field_state = d, tf
    src = (f"2D tension-field solution of this scene (fvkfem.workflow.tension_field, "
           f"refinement {d['refinement']:g}, {d['dofs']} DOFs, eta = "
           f"{d['regularization']['eta']:g})")
    ref.theory["tension_field_2d"] = d
    for k, dm in enumerate(d["drops"]):
        z = dm.get("wrinkled_zone")
        if k < len(ref.drops):
            dr = ref.drops[k]
            dr.L_I = z["L_I"] / scene.length_scale if z else None
            dr.L_O = z["L_O"] / scene.length_scale if z else None
            dr.zone_source = src
    ref.L_I, ref.L_O = ref.drops[0].L_I, ref.drops[0].L_O
    ref.diagnostics.append(f"reference: no axisymmetric theory for this scene; each drop's "
                           f"wrinkled zone and T_I, T_O, phi references come from the {src}")


def _seed_field(scene: Scene, ctx: SolverContext, ref: Reference,
                refinement: float | None) -> None:
    """The tension field a seeded start (``model.initial_state: tension_field``) is made
    from, where it is not the scene's reference (a centred drop): kept as the state only."""
    try:
        d, tf = tension_field_reference(scene, ctx, refinement)
    except FvkError as exc:
        ref.diagnostics.append(f"2D tension field for the seeded start failed: {exc}")
        return
    ref.tension_field_state = tf
    ref.diagnostics.append(f"initial state: the 2D tension field (refinement "
                           f"{d['refinement']:g}, {d['dofs']} DOFs) is solved for the seed "
                           "only; the references stay the axisymmetric theory")


def drop_reference(scene: Scene, index: int) -> tuple[DropReference, str | None]:
    """The isolated-drop theory of drop ``index`` ((reference, diagnostic or None))."""
    d = scene.drops[index]
    sd = SheetDrop(scene.young_modulus, scene.thickness, scene.nu, d.gamma, d.contact_angle,
                   R=d.radius, R_out=scene.outer_radius)
    kw = {"T_pre": scene.outer_tension} if scene.outer_bc == "clamped" else \
        {"T_edge": scene.outer_tension}
    out = DropReference(index)
    try:
        pred = predict(sd, **kw)
    except ModelValidityError as exc:
        return out, f"theory (drops[{index}]): {exc}"
    out.theory = pred.to_dict()
    if pred.wrinkled:
        out.L_I, out.L_O = pred.L_I / scene.length_scale, pred.L_O / scene.length_scale
    return out, None


#: refinement of the reference tension-field solution (its meshes at 0.7 and 1 differ by
#: 1e-4 in T_I and 2e-3 in L_O for two drops at tau_bar = 0.1)
TFT_REFINEMENT = 0.7
_TFT_MEMO: dict[tuple, tuple[dict, Any]] = {}


def needs_tension_field_reference(scene: Scene) -> bool:
    """A drop scene without axial symmetry, run by the 2D FvK model, with some drop below
    the membrane onset (tau_bar_inf < tau_c): no axisymmetric theory, wrinkles expected."""
    if not scene.has_drops or scene.is_axisymmetric or scene.use_tension_field or \
            scene.use_axisymmetric_1d:
        return False
    tau_c = universal_constants().tau_c
    return any(0.0 < d.tau_bar_inf < tau_c for d in scene.drops)


def _tft_key(scene: Scene, refinement: float) -> tuple:
    """What the relaxed membrane depends on (not the bending modulus)."""
    return (scene.length_scale, scene.Y, scene.nu, scene.outer_radius_nd,
            scene.inner_radius_nd, scene.outer_bc, scene.outer_tension_nd,
            scene.inner_tension_nd, scene.pressure_nd, tuple(scene.drops_nd),
            round(float(refinement), 6))


def tension_field_reference(scene: Scene, ctx: SolverContext,
                            refinement: float | None = None) -> tuple[dict, Any]:
    """(``TensionField2D.to_dict()``, the TensionField2D) of ``scene`` at
    ``TFT_REFINEMENT`` x ``refinement`` (at most ``TFT_REFINEMENT``, at least 0.3),
    remembered per process for scenes that differ only in bending (a bendability
    series computes it once)."""
    r = TFT_REFINEMENT * min(1.0, float(refinement if refinement is not None else
                                        scene.discretization.refinement))
    r = max(0.3, r)
    key = _tft_key(scene, r)
    if key not in _TFT_MEMO:
        with ctx.timed("tension_field_2d"):
            tf = solve_tension_field_2d(scene, refinement=r, ctx=ctx, sensitivity=False)
        d = tf.to_dict()
        d["refinement"] = r
        _TFT_MEMO.clear()
        _TFT_MEMO[key] = (d, tf)
    return _TFT_MEMO[key]


def reference_predictions(scene: Scene, ctx: SolverContext, *,
                          fourier: bool = True, refinement: float | None = None) -> Reference:
    """Theory per drop (or the Lamé annulus), the 1D full FvK state and its per-m
    stability, the 2D tension field where it is the reference (module docstring);
    ``refinement``: the run's (``--refinement``), scales the tension field's mesh."""
    ref = Reference(solutions=AxisymSolutions(scene, ctx))
    L = scene.length_scale
    if scene.has_drops:
        for i in range(scene.n_drops):
            dref, diag = drop_reference(scene, i)
            ref.drops.append(dref)
            if diag:
                ref.diagnostics.append(diag if scene.n_drops > 1 else
                                       diag.replace(f" (drops[{i}])", ""))
        first = ref.drops[0]
        if first.theory:
            ref.theory["leading_order"] = first.theory
        ref.L_I, ref.L_O = first.L_I, first.L_O
        if scene.n_drops > 1:
            ref.theory["drops"] = [d.theory or None for d in ref.drops]
            ref.diagnostics.append("theory: each drop's theory (theory.drops) is that of an "
                                   "isolated drop on the same sheet; drop-drop interaction is "
                                   "not in it")
        if scene.ell_bc:
            ref.N_expected = WRINKLE_PREFACTOR * math.sqrt(L / scene.ell_bc)
        if needs_tension_field_reference(scene):
            _tension_field_zones(scene, ctx, ref, refinement)
        elif scene.seeded_start:        # (a failed zones solve is not repeated)
            _seed_field(scene, ctx, ref, refinement)
    elif scene.is_annulus:
        tf = lame_tension_field(scene.inner_tension, scene.outer_tension,
                                scene.inner_radius, scene.outer_radius)
        ref.theory["tension_field"] = tf.to_dict() if hasattr(tf, "to_dict") else vars(tf)
        if tf.wrinkled:
            ref.L_I, ref.L_O = scene.inner_radius / L, tf.L / L
        if scene.bendability:
            ref.N_expected = WRINKLE_PREFACTOR * scene.bendability ** 0.25
    if scene.is_axisymmetric and not scene.is_annulus:
        try:
            sol = ref.solutions.at()
            ref.axisym = sol
            ref.theory["axisym_fvk"] = {k: v for k, v in sol.to_dict().items()
                                        if k not in ("problem",)}
        except FvkError as exc:
            ref.diagnostics.append(f"1D axisymmetric FvK reference failed: {exc}")
    if fourier and scene.needs_stability and scene.is_axisymmetric and \
            (ref.axisym is not None or scene.is_annulus) and not scene.has_pressure:
        try:
            with ctx.timed("fourier_scan"):
                res = scan_modes(base_state(scene, ref.axisym), scene=scene)
            ref.critical_m = res.critical_m if not res.stable else None
            ref.theory["fourier_stability"] = {"critical_m": res.critical_m,
                                               "stable": res.stable,
                                               "lambda_min_critical": float(res.lambda_min.min())}
        except FvkError as exc:
            ref.diagnostics.append(f"Fourier stability of the axisymmetric state failed: {exc}")
    return ref
