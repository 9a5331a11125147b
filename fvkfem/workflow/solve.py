"""The solve phase: the path the case asks for, on the 2D problem.

* no continuation: Newton from the initial state (the projected 1D solution of an
  axisymmetric scene, else the flat pre-strained sheet), falling back to load stepping;
* ``continuation`` in a parameter of :data:`fvkfem.case.parameters.PARAMETERS`: its
  driver (:func:`fvkfem.numerics.bendability.bendability_path` or
  :func:`fvkfem.numerics.arclength.pseudo_arclength`), every step checkpointed, resumed
  from the last checkpoint with ``--resume``;
* with ``model.stability`` (and no bendability path, which checks stability itself): the
  lowest modes of the final state and, if it is unstable, the branch switch along the
  critical one (on a sector: the sector's own m).

At the end of a wrinkled bendability path the axisymmetric state is solved on the same
mesh and the energy gain of wrinkling is an event.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fvkfem.analysis.measure import mode_classifier, sampling_annulus, wrinkle_measure
from fvkfem.analysis.sampling import state_sampler
from fvkfem.case.parameters import PARAMETERS
from fvkfem.case.scene import Scene
from fvkfem.errors import BudgetExceeded, ConvergenceError
from fvkfem.fem import FvKProblem
from fvkfem.io.results import RunRecord
from fvkfem.numerics.arclength import ArclengthState, pseudo_arclength
from fvkfem.numerics.bendability import SLIDE, PathResume, PathStep, bendability_path
from fvkfem.numerics.branch import branch_switch, switch_amplitude
from fvkfem.numerics.context import Observer, SolverContext
from fvkfem.numerics.continuation import equilibrium, natural_parameter
from fvkfem.numerics.descent import minimize_energy
from fvkfem.numerics.stability import problem_stability

from .checkpoints import Checkpoints, clean_events
from .mesh import sector_m
from .problem import initial_state
from .reference import Reference
from .seed import tension_field_seed


def _start(P: FvKProblem, scene: Scene, rec: RunRecord, axisym) -> np.ndarray:
    return initial_state(P, scene, axisym, log=rec.log, diagnose=rec.diagnose)


def single_solve(P: FvKProblem, scene: Scene, ref: Reference, ctx: SolverContext,
                 rec: RunRecord) -> np.ndarray:
    """Newton from the initial state (no continuation)."""
    x = _start(P, scene, rec, lambda: ref.axisym)
    res = equilibrium(P, x, ctx)
    rec.update(newton_iterations=res.iterations)
    return res.x


#: iterations of the descent from a tension-field seed (two_drops_seeded at 208k DOFs
#: took 114, most of them a slow slide of the pattern at |R| ~ 1e-6..1e-4;
#: validation/benchmarks/pipeline_drops.md)
SEED_MAX_ITER = 600
#: seconds between checkpoints of that descent (and one at its end or failure)
SEED_CHECKPOINT_S = 60.0


def seeded_solve(P: FvKProblem, scene: Scene, ref: Reference, ctx: SolverContext,
                 rec: RunRecord, ckpt: Checkpoints, events: list[dict]) -> np.ndarray:
    """``model.initial_state: tension_field``: energy descent from the tension-field seed
    (:mod:`fvkfem.workflow.seed`) to a stable state at the case's values.

    The descent's state is checkpointed every ``SEED_CHECKPOINT_S`` (``--resume``
    continues from the last one) and when it fails (the error names the file)."""
    resumed = ckpt.resumed if ckpt.resumed is not None and \
        ckpt.resumed["state"].get("kind") == "descent" else None
    kw: dict[str, Any] = {}
    if resumed is not None:
        st = resumed["state"]
        info, x0 = dict(st["seed"]), resumed["x"]
        kw = {"history0": list(st["history"]), "shift0": float(st["shift"])}
        rec.log(f"initial state: the descent's checkpoint after {len(st['history']) - 1} "
                "iterations (--resume)")
    else:
        seed = tension_field_seed(P, scene, ref.tension_field_state)
        for note in seed.notes:
            rec.diagnose(f"initial state: {note}")
        info, x0 = seed.to_dict(), seed.x
        info["energy_seed"] = P.energy(seed.x)
        rec.log("initial state: the 2D tension field with wrinkles N = "
                + ", ".join("-" if n is None else str(n) for n in seed.numbers)
                + " (per drop), relaxed by energy descent")
    rec.update(initial_state=info)          # before the descent: a failed run keeps it
    last = [time.perf_counter()]

    def save(x: np.ndarray, history: list[dict], shift: float, force: bool = False) -> None:
        """Checkpoint the descent (what minimize_energy needs to continue exactly)."""
        if force or time.perf_counter() - last[0] >= SEED_CHECKPOINT_S:
            h = history[-1]
            ckpt.steps.append({"kind": "descent", "iteration": h.get("iteration"),
                               "residual": h.get("residual"), "energy": h.get("energy")})
            ckpt.save(x, {"kind": "descent", "seed": info, "shift": shift,
                          "history": history}, {})
            last[0] = time.perf_counter()

    try:
        res = minimize_energy(P, x0, ctx, max_iter=SEED_MAX_ITER, on_state=save, **kw)
    except ConvergenceError as exc:
        x_last, hist = exc.details.get("x"), exc.details.get("history")
        if x_last is not None and hist:
            save(x_last, hist, float(hist[-1].get("shift") or 0.0), force=True)
            exc.args = (f"{exc.args[0]}; its last state is checkpointed in {ckpt.dir} "
                        "(fvkfem run --resume continues the descent)",)
        raise
    save(res.x, res.history, 0.0, force=True)        # the end state: --resume skips it all
    history = res.history[-1] if res.history else {}
    info.update(descent_iterations=int(res.iterations),
                residual=float(res.residual_norm), energy=P.energy(res.x),
                descent_end=history.get("mode") or "converged",
                energy_unit="Y L^2 (problem units, as the path's events)")
    events.append({"event": "tension-field start", **info,
                   "note": "one state at the case's values, not a path: the stable state "
                           "the energy descent reaches from the seed, not the one a slow "
                           "increase of the bendability would select"})
    rec.update(newton_iterations=int(res.iterations), initial_state=info,
               events=clean_events(events))
    if scene.needs_stability:
        rec.update(stability={"final_state": _final_stability(
            P, res.inertia, res.zero_modes, "the final state: the energy minimum reached "
            "by descent from the tension-field seed (no path; model.initial_state)")})
    return res.x


def check_and_switch(P: FvKProblem, x: np.ndarray, scene: Scene, ref: Reference,
                     ctx: SolverContext, rec: RunRecord, sector: float | None,
                     events: list[dict]) -> np.ndarray:
    """The lowest modes of the state (labelled on the sampling circles of the first drop,
    or of the annulus); switch along the critical one if it is unstable."""
    r_lo, r_hi = sampling_annulus(scene, *ref.zone(0))
    classify = mode_classifier(P, scene.drop_center(0), np.linspace(r_lo, r_hi, 5))
    st = problem_stability(P, x, ctx, classify=classify, preferred_m=sector_m(sector))
    primary = {**st.to_dict(), "state": "the primary branch: the equilibrium Newton reached "
               "(the axisymmetric branch of an axisymmetric scene), before any switch"}
    final = {"stable": st.stable, "n_negative": st.n_negative,
             "state": "the final state (the one analysed): the primary branch itself"}
    if not st.stable:
        amp = switch_amplitude(P, x, scene.stress_scale / scene.Y if scene.Y else None)
        x, res, info = branch_switch(P, x, st.switch_mode(sector_m(sector)), amplitude=amp,
                                     ctx=ctx)
        events.append({"event": "onset", **info})
        rec.update(events=clean_events(events))
        final = _final_stability(P, res.inertia, res.zero_modes,
                                 "the final state: the energy minimum reached by the branch "
                                 "switch")
    rec.update(stability={"primary_branch": primary, "final_state": final})
    return x


def _final_stability(P: FvKProblem, inertia: tuple | None, zero_modes: int, what: str) -> dict:
    """Stability of the final state from the inertia of its tangent (negative pivots of
    numerically zero symmetry modes, e.g. the rotation of a wrinkle pattern, excluded)."""
    if inertia is None:
        return {"stable": None, "n_negative": None, "state": what,
                "note": "no factorisation of the final tangent"}
    n = int(inertia[1]) - int(P.inertia_offset) - int(zero_modes or 0)
    return {"stable": n <= 0, "n_negative": max(n, 0), "zero_modes": int(zero_modes or 0),
            "state": what, "method": "inertia of the final tangent (Sylvester)"}


def bendability_run(P: FvKProblem, scene: Scene, ref: Reference, ctx: SolverContext,
                    rec: RunRecord, ckpt: Checkpoints, sector: float | None,
                    eps_end: float) -> tuple[np.ndarray, list[PathStep]]:
    """Continuation in ε⁻¹ (checkpointed; resumed from ``ckpt.resumed`` if set)."""
    cont = scene.continuation
    resume = None
    if ckpt.resumed is not None:
        st, arr = ckpt.resumed["state"], ckpt.resumed["arrays"]
        resume = PathResume(
            float(st["s"]), float(st["h"]), st["branch"], arr.get("x_prev"),
            None if st["s_prev"] is None else float(st["s_prev"]), int(st["iterations"]),
            st["method"], None if st["inertia"] is None else tuple(st["inertia"]))
        x = ckpt.resumed["x"]
        ckpt.skip = 1          # the path's first step repeats the checkpointed one
        eps_start = 10.0 ** resume.s
    else:
        eps_start = float(cont["start"])
        x = _start(P, scene, rec, lambda: ref.solutions.at("bending_modulus",
                                                           scene.B_at(eps_start)))
        res = equilibrium(P, x, ctx)
        x = res.x
        rec.update(newton_iterations=res.iterations)
    # the path's wrinkle number is labelled about the first drop (as in check_and_switch)
    r_lo, r_hi = sampling_annulus(scene, *ref.zone(0))
    center = scene.drop_center(0)
    ckpt.follow(lambda step: step.to_dict(),
                lambda s: ({"kind": "bendability", "s": s.s, "h": s.h, "branch": s.branch,
                            "s_prev": s.s_prev, "iterations": s.iterations,
                            "method": s.method,
                            "inertia": None if s.inertia is None else list(s.inertia)},
                           {"x_prev": s.x_prev}))
    x, _, _ = bendability_path(
        P, x, eps_start, eps_end, scene.D_at, ctx,
        measure=_path_measure(P, scene, ref),
        classify=mode_classifier(P, center, np.linspace(r_lo, r_hi, 5)),
        monitor_stability=scene.needs_stability, resume=resume, preferred_m=sector_m(sector))
    steps = list(ckpt.steps)
    events = ckpt.events
    if any(e.get("event") == "onset" for e in events) and not any(
            e.get("event") == "energy gain" for e in events):
        events.append(energy_gain(P, x, scene, ref, ctx, rec, eps_end,
                                  eps_stable=float(cont["start"]),
                                  unwrinkled=_last_unwrinkled(ckpt),
                                  budget=GainBudget.for_path(steps)))
    iters = [s["iterations"] for s in steps]
    last = steps[-1] if steps else {}
    onset = next((e for e in events if e.get("event") == "onset"), None)
    rec.update(newton_iterations=int(np.sum(iters)),
               newton_iterations_per_step=float(np.mean(iters)),
               path=steps, events=events)
    if scene.needs_stability:
        rec.update(stability={
            "primary_branch": None if onset is None else {
                "stable": False if onset.get("n_negative") else None,
                "n_negative": onset.get("n_negative"),
                "eps_inv": onset.get("eps_inv"),
                "state": "the primary (axisymmetric) branch at the onset",
                **({"detected": onset["detected"]} if "detected" in onset else {})},
            "final_state": {"stable": last.get("stable"),
                            "state": f"the final state ({last.get('branch')} branch, the "
                                     "one analysed)",
                            "method": "inertia of the last converged tangent"}})
    return x, [PathStep(**d) for d in steps]


def _path_measure(P: FvKProblem, scene: Scene, ref: Reference):
    """The bendability path's wrinkle measure: about the first drop, on 40 circles across
    its predicted zone (:func:`~fvkfem.analysis.measure.wrinkle_measure`)."""
    r_lo, r_hi = sampling_annulus(scene, *ref.zone(0))
    return wrinkle_measure(P, scene.drop_center(0), np.linspace(r_lo, r_hi, 40))


def _last_unwrinkled(ckpt: Checkpoints, n: int = 2) -> list[tuple[float, np.ndarray]]:
    """(ε⁻¹, x) of the path's last ``n`` checkpointed unwrinkled steps, the last first
    (just below the onset); a damaged file is skipped; empty if there is none."""
    out = []
    for i in range(len(ckpt.steps) - 1, -1, -1):
        if ckpt.steps[i].get("branch") == "axisymmetric":
            x = ckpt.state_at(i)
            if x is not None:          # a damaged file: the unwrinkled step before it
                out.append((float(ckpt.steps[i]["eps_inv"]), x))
                if len(out) == n:
                    break
    return out


class _BranchProgress(Observer):
    """Log lines of the energy gain's march along the unwrinkled branch (its solves run on
    a context of their own, whose steps are not the path's checkpoints); past
    ``budget.deadline`` the next iteration raises :class:`~fvkfem.errors.BudgetExceeded`."""

    def __init__(self, log, eps_of_D, budget: "GainBudget | None" = None):
        self.log, self.eps_of_D, self.budget = log, eps_of_D, budget

    def on_step(self, step: Any, x: np.ndarray, state: Any) -> None:
        self.log(f"energy gain: unwrinkled branch at eps^-1 = {self.eps_of_D(step['D']):.4g} "
                 f"({step['iterations']} Newton iterations)")

    def on_iteration(self, solver: str, iteration: int, info: dict) -> None:
        if iteration:
            self.log(f"  energy gain: {solver} iteration {iteration}, "
                     f"|R| = {info.get('residual', float('nan')):.3e}")
        if self.budget is not None:
            self.budget.check()


#: the energy gain's marches along the unwrinkled branch may spend at most this fraction
#: of the path's own solve time (the sum of its steps' wall times), and at least
#: ENERGY_GAIN_MIN_BUDGET seconds: the gain is a by-product of the wrinkled state (seen:
#: two drops 4 R apart, two failed marches of ~3,000 s after a path of ~3,800 s)
ENERGY_GAIN_BUDGET = 0.5
ENERGY_GAIN_MIN_BUDGET = 300.0


@dataclass
class GainBudget:
    """The wall-time budget of the energy gain's marches (seconds, from ``t0``)."""

    seconds: float
    path_seconds: float
    t0: float = field(default_factory=time.perf_counter)

    @classmethod
    def for_path(cls, steps: list[dict]) -> "GainBudget":
        """max(ENERGY_GAIN_MIN_BUDGET, ENERGY_GAIN_BUDGET × Σ wall_time_s of the path)."""
        path = float(sum(st.get("wall_time_s") or 0.0 for st in steps))
        return cls(max(ENERGY_GAIN_MIN_BUDGET, ENERGY_GAIN_BUDGET * path), path)

    @property
    def spent(self) -> float:
        return time.perf_counter() - self.t0

    def check(self) -> None:
        if self.spent > self.seconds:
            raise BudgetExceeded(
                f"its time budget of {self.seconds:.0f} s (max({ENERGY_GAIN_MIN_BUDGET:g} s, "
                f"{ENERGY_GAIN_BUDGET:g} x the path's {self.path_seconds:.0f} s)) was spent "
                f"after {self.spent:.0f} s", budget_s=self.seconds, spent_s=self.spent)


def energy_gain(P: FvKProblem, x: np.ndarray, scene: Scene, ref: Reference,
                ctx: SolverContext, rec: RunRecord, eps_end: float, *,
                eps_stable: float | None = None,
                unwrinkled: list[tuple[float, np.ndarray]] | None = None,
                budget: GainBudget | None = None) -> dict:
    """The wrinkling energy gain at the end of a path: E(wrinkled) − E(axisymmetric).

    The axisymmetric (unwrinkled) state at ε⁻¹ = ``eps_end`` is solved on the same mesh,
    so the difference removes the discretisation error common to both states, as at the
    branch switch: Newton from the 1D solution at that bendability (from the flat or
    projected start where no 1D theory exists). Far past the onset of a scene without
    one (two drops) that Newton can fail; then the unwrinkled branch is followed instead
    from ``eps_stable`` (the path's stable start) in the bending modulus D to
    D(``eps_end``), Newton at each step (:func:`~fvkfem.numerics.continuation.
    natural_parameter`, on a context of its own so the path's checkpoints stay the
    path's; its steps and iterations are logged). It starts from ``unwrinkled`` = [(ε⁻¹,
    x), ...], the path's last unwrinkled states (just below the onset, the last first:
    a march that ends on wrinkles or fails is tried once more from the one before), when
    the path has them, in log steps of D, a twelfth of the span first (the full span,
    tried first, costs a failed Newton of ~2 min at 2e5 DOFs), with the residual line
    search (the branch is a saddle there), and stops once its step falls below
    :data:`MARCH_MIN_STEP` of the span. A scene without axisymmetric theory goes
    straight to that march when the path has such a state: its unwrinkled state is the
    path's primary branch continued. If that fails too, the event has
    ``energy_axisymmetric`` None and says why (a diagnostic too): the wrinkled state and
    its analysis stand, only ΔE is missing. The marches together spend at most
    ``budget`` (:class:`GainBudget`, from the path's own time); once it is spent no
    further march starts, and the event says so. P's parameters are those of the path's
    end again on return (a march stopped inside a load-stepped Newton would otherwise
    leave its load factor behind).
    """
    saved = P.params
    try:
        return _energy_gain(P, x, scene, ref, ctx, rec, eps_end, eps_stable=eps_stable,
                            unwrinkled=unwrinkled, budget=budget)
    finally:
        for name, value in saved.items():
            P.set_param(name, value)


def _energy_gain(P: FvKProblem, x: np.ndarray, scene: Scene, ref: Reference,
                ctx: SolverContext, rec: RunRecord, eps_end: float, *,
                eps_stable: float | None = None,
                unwrinkled: list[tuple[float, np.ndarray]] | None = None,
                budget: GainBudget | None = None) -> dict:
    """:func:`energy_gain` without the restoring of P's parameters."""
    if eps_end == scene.bendability:
        axisym = lambda: ref.solutions.at()                       # noqa: E731
    else:
        axisym = lambda: ref.solutions.at("bending_modulus", scene.B_at(eps_end))  # noqa: E731
    e_w = float(P.energy(x))
    # (the path's first step is at 10**log10(start), which can fall an ulp below start)
    unwrinkled = [u for u in (unwrinkled or []) if eps_stable is not None and
                  eps_stable * (1 - 1e-9) <= u[0] < eps_end]
    why = None
    if scene.is_axisymmetric or not unwrinkled:
        try:
            res = equilibrium(P, _start(P, scene, rec, axisym), ctx)
            x_ax, iterations = res.x, res.iterations
        except ConvergenceError as exc:
            if eps_stable is None or not eps_stable < eps_end:
                return _no_energy_gain(P, scene, rec, eps_end, e_w, exc)
            why = (f"Newton did not reach the unwrinkled state at eps^-1 = {eps_end:.4g} "
                   f"from its start ({exc})")
    else:
        # no axisymmetric theory (several drops, an off-centre drop): the unwrinkled state
        # is the path's primary branch continued, not whatever Newton from the flat sheet
        # finds far past the onset (seen: stalled at |R| ~ 1e-5 after 114 s at 2e5 DOFs)
        why = "no axisymmetric theory gives a start for Newton"
    if why is not None:
        # from the path's last unwrinkled step; if that march ends on wrinkles (or fails),
        # once more from the unwrinkled step before it, further below the onset (on a mesh
        # without the scene's symmetry the branch from just below an imperfect onset opens
        # onto the wrinkled state: seen on the coarse quickstart sector once its onset was
        # bracketed to 0.02 decades, 683.6 -> 709.7; from 666.8 the march reached the
        # state Newton reaches)
        starts = list(unwrinkled) if unwrinkled else [None]
        failed: list[str] = []
        for k, start in enumerate(starts):
            eps_from = start[0] if start is not None else eps_stable
            if budget is not None and k:
                try:
                    budget.check()
                except BudgetExceeded as exc:
                    failed.append(f"no march from eps^-1 = {eps_from:.4g}: {exc}")
                    reached = exc
                    break
            reached = _march_unwrinkled(P, scene, ref, ctx, rec, eps_end, eps_from,
                                        start[1] if start is not None else None,
                                        why if k == 0 else "the march from the later step "
                                        "did not reach it", budget)
            if not isinstance(reached, Exception):
                break
            failed.append(f"the march from eps^-1 = {eps_from:.4g}: {reached}")
            if isinstance(reached, BudgetExceeded):
                break
        if isinstance(reached, Exception):
            # every march's reason, not only the last one's
            return _no_energy_gain(P, scene, rec, eps_end, e_w, reached if len(failed) == 1
                                   else ConvergenceError("; ".join(failed)))
        x_ax, iterations = reached
    e_ax = float(P.energy(x_ax))
    rec.log(f"energy gain of wrinkling at eps^-1 = {eps_end:.4g}: "
            f"{e_w - e_ax:.6e} ({(e_w - e_ax) / abs(e_ax):+.3e} relative)")
    return {"event": "energy gain", "eps_inv": float(eps_end), "energy_axisymmetric": e_ax,
            "energy_wrinkled": e_w, "axisymmetric_newton_iterations": iterations}


#: the shortest step of the energy gain's march along the unwrinkled branch, as a
#: fraction of its span in ln D (see _march_unwrinkled)
MARCH_MIN_STEP = 1e-2


def _march_unwrinkled(P: FvKProblem, scene: Scene, ref: Reference, ctx: SolverContext,
                      rec: RunRecord, eps_end: float, eps_from: float,
                      x_from: np.ndarray | None, why: str, budget: GainBudget | None = None
                      ) -> tuple[np.ndarray, int] | ConvergenceError | BudgetExceeded:
    """(x, Newton iterations) of the unwrinkled state at ``eps_end``, followed in D from
    (``eps_from``, ``x_from``; None: solved there from the 1D start), or the error that
    stopped it (see :func:`energy_gain`)."""
    rec.log(f"energy gain: {why}; following the unwrinkled branch from eps^-1 = "
            f"{eps_from:.4g} " + ("(an unwrinkled step of the path) " if x_from is not None
                                  else "") + "in the bending modulus")
    D_from, D_end = scene.D_at(eps_from), scene.D_at(eps_end)
    own = SolverContext(ctx.backend, log=rec.log, observers=[
        _BranchProgress(rec.log, lambda D: eps_from * D_from / D, budget)])  # D ∝ ε, fixed Y
    try:
        P.set_param("D", D_from)
        if x_from is not None:
            x0 = x_from
        else:
            x0 = equilibrium(P, _start(P, scene, rec, lambda: ref.solutions.at(
                "bending_modulus", scene.B_at(eps_from))), own).x
        # log steps in D (it spans a factor eps_end/eps_from), a twelfth of the span
        # first, growing by 1.5; the residual line search: past the onset this branch
        # is a saddle, and the energy's would lead Newton off it towards wrinkles. It
        # stops when a step would fall below MARCH_MIN_STEP of the span: there the
        # unwrinkled branch itself turns or bifurcates (seen: two drops 8 R apart on a
        # 16 R sheet, steps of 0.1 % at eps^-1 = 135.7 for 45 min, 300 s each)
        path = natural_parameter(P, x0, own, param="D", start=D_from, target=D_end,
                                 log_spacing=True,
                                 first_step=math.log(D_end / D_from) / 12.0, grow=1.5,
                                 min_step=MARCH_MIN_STEP,
                                 max_steps=60, max_iter=12, line_search="residual")
    except (ConvergenceError, BudgetExceeded) as exc:
        return exc
    # on a mesh without the scene's symmetry the branch followed from below the onset
    # can open onto the wrinkled state (as the path itself can): refuse an end state
    # whose wrinkle amplitude grew past the slide threshold of the path
    measure = _path_measure(P, scene, ref)
    measure(x0)
    rel0 = measure.last_relative or 0.0
    measure(path.x)
    rel1 = measure.last_relative or 0.0
    if rel1 > SLIDE[0] and rel1 > SLIDE[1] * rel0:
        return ConvergenceError(f"the march ended on a wrinkled state (wrinkle amplitude "
                                f"{rel1:.2e} of the mean deflection, {rel0:.2e} at its "
                                "start)")
    return path.x, int(sum(st["iterations"] for st in path.steps))


def _no_energy_gain(P: FvKProblem, scene: Scene, rec: RunRecord, eps_end: float, e_w: float,
                    exc: Exception) -> dict:
    """The energy-gain event when the unwrinkled state was not reached (see energy_gain)."""
    P.set_param("D", scene.D_at(eps_end))
    why = (f"the unwrinkled state at eps^-1 = {eps_end:.4g} was not reached on this mesh "
           f"({exc})")
    rec.diagnose(f"energy gain of wrinkling not computed: {why}; the wrinkled state and "
                 "its analysis are unaffected")
    return {"event": "energy gain", "eps_inv": float(eps_end), "energy_axisymmetric": None,
            "energy_wrinkled": e_w, "not_computed": why}


def load_run(P: FvKProblem, scene: Scene, ref: Reference, ctx: SolverContext,
             rec: RunRecord, ckpt: Checkpoints) -> np.ndarray:
    """Continuation in pressure or pre-tension by pseudo-arclength (checkpointed)."""
    cont = scene.continuation
    key = cont["parameter"]
    cp = PARAMETERS[key]
    name, to_nd, unit = cp.problem_param(scene), cp.factor(scene), cp.unit
    start, stop = float(cont["start"]), float(cont["stop"])
    L, Y = scene.length_scale, scene.Y
    resume = None
    if ckpt.resumed is not None:
        st, arr = ckpt.resumed["state"], ckpt.resumed["arrays"]
        resume = ArclengthState(float(st["sigma"]), float(st["mu"]), float(st["h"]),
                                float(st["md"]), st["n_negative"], int(st["k"]),
                                arr["y"], arr["yd"], bool(st["done"]))
        x = ckpt.resumed["x"]
    else:
        P.set_param(name, start * to_nd)
        if key == "pressure" and start == 0.0 and not scene.has_drops:
            axisym = lambda: None          # noqa: E731  (no load at the start: flat sheet)
        else:
            field1d = cp.axisym_field(scene)
            axisym = lambda: ref.solutions.at(field1d, start)     # noqa: E731
        x = _start(P, scene, rec, axisym)
        x = equilibrium(P, x, ctx).x
    center = np.array([[scene.drop_center(0)[0]], [scene.drop_center(0)[1]]])

    def measure(xs):
        if scene.is_annulus:
            return {}
        return {"center_deflection": float(state_sampler(P, xs)(center)[0])}

    def to_si(step) -> dict:
        cd = step.extra.get("center_deflection")
        return {"parameter": key, "value": step.lam / to_nd, "unit": unit,
                "energy": step.energy * Y * L**2, "w_max": step.w_max * L,
                "center_deflection": None if cd is None else cd * L,
                "iterations": step.iterations, "method": step.method,
                "dparameter_ds": step.lam_dot, "negative_eigenvalues": step.n_negative,
                "stable": None if step.n_negative is None else step.n_negative == 0,
                "arclength_step": step.arclength, "wall_time_s": step.wall_time_s}

    def event_si(e: dict) -> dict:
        out = {k: v for k, v in e.items() if k not in ("lam", "bracket_lam")}
        out.update(parameter=key, value=e["lam"] / to_nd,
                   bracket=[v / to_nd for v in e["bracket_lam"]], unit=unit)
        return out

    ckpt.follow(to_si,
                lambda s: ({"kind": "load", "sigma": s.sigma, "mu": s.mu, "h": s.h,
                            "md": s.md, "n_negative": s.n_negative, "k": s.k,
                            "done": s.done}, {"y": s.y, "yd": s.yd}),
                event_si)
    x, _, _ = pseudo_arclength(
        P, x, name, start * to_nd, stop * to_nd, ctx, spacing=cont.get("spacing", "linear"),
        initial_steps=int(cont.get("initial_steps", 10)),
        max_steps=int(cont.get("max_steps", 200)), monitor_stability=scene.needs_stability,
        measure=measure, resume=resume)
    steps = list(ckpt.steps)
    events = ckpt.events
    iters = [s["iterations"] for s in steps]
    folds = [e for e in events if e["event"] == "fold"]
    rec.update(newton_iterations=int(np.sum(iters)),
               newton_iterations_per_step=float(np.mean(iters)) if iters else None,
               path=steps, events=events,
               continuation={"parameter": key, "problem_parameter": name, "unit": unit,
                             "start": start, "stop": stop, "steps": len(steps),
                             "folds": len(folds), "method": "pseudo-arclength (Keller), "
                             "landing on stop by Newton; fvkfem.numerics.arclength"})
    return x


def solve(P: FvKProblem, scene: Scene, ref: Reference, ctx: SolverContext, rec: RunRecord,
          ckpt: Checkpoints, sector: float | None, eps_end: float | None
          ) -> tuple[np.ndarray, list[PathStep]]:
    """The whole solve phase; returns (state, bendability path steps)."""
    key = scene.continuation["parameter"] if scene.continuation else None
    driver = PARAMETERS[key].driver if key else None
    steps: list[PathStep] = []
    events: list[dict[str, Any]] = []
    if driver == "bendability":
        x, steps = bendability_run(P, scene, ref, ctx, rec, ckpt, sector, eps_end)
    elif driver == "arclength":
        x = load_run(P, scene, ref, ctx, rec, ckpt)
        events = list(rec.summary.get("events") or [])
    elif scene.seeded_start:
        x = seeded_solve(P, scene, ref, ctx, rec, ckpt, events)
    else:
        x = single_solve(P, scene, ref, ctx, rec)
    if driver != "bendability" and scene.needs_stability and not scene.seeded_start:
        x = check_and_switch(P, x, scene, ref, ctx, rec, sector, events)
    rec.update(converged=True)
    return x, steps
