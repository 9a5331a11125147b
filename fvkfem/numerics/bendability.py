"""Continuation in bendability ε⁻¹: onset bracketing, branch switching, wrinkled branch.

:func:`bendability_path` marches s = log10 ε⁻¹ from ``eps_start`` to ``eps_end`` with
the bending modulus set by ``D_of_eps`` (the problem parameter ``D``):

* primary (axisymmetric) branch: Newton; the inertia of each converged tangent is
  checked (Sylvester); a step that lands on an unstable state is rejected and halved
  until the last stable and the first unstable points are at most ``onset_resolution``
  decades apart, so the switch starts close to the bifurcation; there the lowest modes
  are computed (:func:`fvkfem.numerics.stability.analyse_stability`) and the branch is
  switched along the critical one (:func:`fvkfem.numerics.branch.branch_switch`);
* wrinkled branch: Newton from the secant predictor (the tangent predictor on the first
  step after a switch), accepted if the tangent is positive definite (numerically zero
  pattern-rotation modes aside), else an energy descent; a Newton that does not converge
  halves the step first (a descent only once the step is below 4·``min_step``);
* a primary branch whose Newton fails is followed by an energy descent (event
  ``primary branch lost``);
* a primary-branch step that is stable by its inertia but carries wrinkles (amplitude
  above :data:`SLIDE` of the mean deflection, grown :data:`SLIDE`-fold in one step) is an
  ``onset`` detected by amplitude: on a mesh without the scene's exact symmetry the
  bifurcation is imperfect and Newton can follow the branch that opens continuously onto
  the stable wrinkled state without a negative pivot ever showing (seen: the quickstart
  on a coarse sector from ε⁻¹ = 500 ended "axisymmetric" at the wrinkled state's energy).
  Such a step is rejected and halved like an unstable one, so this onset too is
  bracketed to ``onset_resolution`` and the wrinkled branch starts with a short step (a
  slide accepted over a long step went on with it: the full-disc quickstart slid at
  ε⁻¹ = 647.6 over 0.19 decades, then jumped to 874 and descended from m = 18 to 22).

Events (``onset`` with the critical m, eigenvalues and bracket; ``wrinkle number
change`` with both m and energies; ``primary branch lost``) go to ``ctx``'s observers and
are returned; every step goes to ``on_step(step, x, state)`` with its
:class:`PathResume` state, from which ``resume=`` continues exactly.

Geometry stays outside: ``measure(x) -> (m, amplitude)`` gives the wrinkle number of a
state and ``classify(vector) -> (m, purity)`` labels eigenvectors (the FEM/analysis side
builds both).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any, Callable

import numpy as np

from fvkfem.errors import ConvergenceError, NumericalError

from .branch import branch_switch, switch_amplitude
from .context import SolverContext, context_or_default
from .continuation import StepControl, secant_predictor
from .descent import descend, descend_after_newton
from .newton import newton
from .stability import Classifier, is_unstable, problem_stability

Measure = Callable[[np.ndarray], "tuple[int | None, float | None]"]

#: a primary-branch step whose wrinkle amplitude (relative to the mean deflection, the
#: measure's ``last_relative``) exceeds SLIDE[0] and grew more than SLIDE[1]-fold since
#: the last primary step has slid onto the wrinkled branch (see the module docstring)
SLIDE = (1e-3, 3.0)


@dataclass
class PathStep:
    """One converged point of the bendability path."""

    eps_inv: float
    D: float
    energy: float
    iterations: int
    method: str
    branch: str              # axisymmetric | wrinkled
    wrinkle_number: int | None
    amplitude: float | None
    stable: bool | None
    wall_time_s: float
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class PathResume:
    """The state of :func:`bendability_path` at a recorded step: enough to continue it.

    ``s`` = log10 ε⁻¹ of the step, ``h`` the next step [decades, signed], ``branch``,
    the secant predictor's previous point (``x_prev``, ``s_prev``; None after a branch
    switch), and the step's Newton ``iterations``, ``method`` and tangent ``inertia``.
    """

    s: float
    h: float
    branch: str
    x_prev: np.ndarray | None
    s_prev: float | None
    iterations: int
    method: str
    inertia: tuple | None = None

    def first_point(self, x: np.ndarray):
        """(result, method, wall time) of the checkpointed step, as a solve returns."""
        return SimpleNamespace(x=x, iterations=self.iterations, inertia=self.inertia), \
            self.method, 0.0


def tangent_predictor(problem: Any, x: np.ndarray, D_of_eps: Callable[[float], float],
                      s: float, ctx: SolverContext | None = None) -> np.ndarray:
    """dx/ds at a converged state, s = log10 ε⁻¹: K dx/dD = −∂R/∂D, dD/ds = D'(ε⁻¹) ε⁻¹ ln 10
    (finite difference of D_of_eps in s). Falls back to zero if the solve fails."""
    try:
        K = problem.tangent(x)
        dR = problem.d_residual_d_param(x, "D")
        dxdD = -context_or_default(ctx).linear_solver().factorize(K.tocsr()).solve(dR)
        ds = 1e-6
        dDds = (D_of_eps(10.0 ** (s + ds)) - D_of_eps(10.0 ** (s - ds))) / (2 * ds)
        t = dxdD * dDds
        return t if np.all(np.isfinite(t)) else np.zeros_like(x)
    except (NumericalError, RuntimeError, ValueError, ArithmeticError):
        return np.zeros_like(x)   # e.g. a singular tangent exactly at a bifurcation


def bendability_path(problem: Any, x0: np.ndarray, eps_start: float, eps_end: float,
                     D_of_eps: Callable[[float], float], ctx: SolverContext | None = None, *,
                     measure: Measure, classify: Classifier | None = None,
                     monitor_stability: bool = True, first_step: float = 0.25,
                     max_step: float = 0.5, min_step: float = 0.01,
                     start_branch: str = "axisymmetric",
                     switch_amplitude_value: float | None = None,
                     onset_resolution: float = 0.02, resume: PathResume | None = None,
                     preferred_m: int | None = None
                     ) -> tuple[np.ndarray, list[PathStep], list[dict]]:
    """March log10 ε⁻¹ from eps_start to eps_end; returns (x, steps, events).

    See the module docstring. ``resume=state`` (with x0 = that step's x) continues
    exactly from a recorded step: it is not solved again, the first returned step
    repeats it, and ``events`` holds only the new events. ``preferred_m``: the
    wavenumber of a cyclic sector (the switch follows it).
    """
    ctx = context_or_default(ctx)
    control = StepControl(first_step, min_step, max_step, grow_at=4, shrink_at=8,
                          grow=1.5, shrink=0.7, cut=0.5, floor=False)
    s, s_end = math.log10(eps_start), math.log10(eps_end)
    h = control.initial * (1 if s_end >= s else -1)
    x = np.array(x0, float)
    branch = start_branch
    steps: list[PathStep] = []
    events: list[dict] = []
    x_prev, s_prev = None, None
    amp_primary = None          # wrinkle amplitude of the last primary-branch step
    slide_seen = False          # a step was rejected as slid since the last primary step
    if resume is not None:  # continue a checkpointed path: x0 is converged at resume.s
        s, h, branch = resume.s, resume.h, resume.branch
        x_prev, s_prev = resume.x_prev, resume.s_prev
        problem.set_param("D", D_of_eps(10.0**s))

    # one PARDISO handle for every Newton of the path: the tangent's sparsity pattern is
    # fixed, so its symbolic analysis (ordering) is done once, not once per step (at 2.1e5
    # DOFs a first factorisation took 7.4 s, a repeated one 4.9 s). Its factors are
    # released before the building blocks that factorise on their own handles (descent,
    # eigen-analysis, branch switch, tangent predictor), so that no two factorisations
    # are held at once, as before (the memory guard's estimate assumes that)
    solver = ctx.linear_solver()

    def add_event(ev: dict) -> None:
        events.append(ev)
        ctx.event(ev)

    def wrinkles_of(xs: np.ndarray) -> tuple[int | None, float | None, bool]:
        """(m, amplitude, slid): ``slid`` if ``xs``, reached on the primary branch from
        a primary step, carries wrinkles (relative amplitude above SLIDE[0], grown more
        than SLIDE[1]-fold since the last primary step; module docstring). Once a step
        was rejected as slid, the shorter tries need only the first (a smooth ramp of
        the amplitude grows less than SLIDE[1]-fold over a short step)."""
        m_, amp_ = measure(xs)
        rel = getattr(measure, "last_relative", None)
        slid = branch == "axisymmetric" and monitor_stability and bool(steps) and \
            steps[-1].branch == "axisymmetric" and rel is not None and \
            rel > SLIDE[0] and (slide_seen or amp_ > SLIDE[1] * (amp_primary or 0.0))
        return m_, amp_, bool(slid)

    def solve_at(si: float, xg: np.ndarray, step: float = 0.0):
        problem.set_param("D", D_of_eps(10.0**si))
        t0 = time.perf_counter()
        if branch == "axisymmetric":
            try:
                res = newton(problem, xg, ctx, linear_solver=solver)
                method = "newton"
                if monitor_stability and getattr(res, "inertia", None) is None:
                    # converged without factorising (0 iterations: e.g. the flat Lamé
                    # state of an annulus does not depend on D): the inertia is still due
                    fac = ctx.linear_solver().factorize(problem.tangent(res.x).tocsr())
                    res.inertia = fac.inertia
            except ConvergenceError as exc:
                # near an instability the primary branch's Newton stalls: descend the
                # energy instead; it stops only at a stable state (reported as an event)
                ctx.log(f"Newton failed on the primary branch ({exc}); energy descent")
                solver.release()
                res = descend_after_newton(problem, xg, exc, ctx)
                method = "energy-descent"
        else:
            failed = None
            try:
                res = newton(problem, xg, ctx, max_iter=15, linear_solver=solver)
                method = "newton"
            except ConvergenceError as exc:
                # the predictor was too far for Newton: a shorter step first (the outer
                # loop halves it); an energy descent only once steps are already short
                if abs(step) > 4 * control.minimum:
                    raise
                res, failed = None, exc
            if res is not None and res.inertia is not None and \
                    res.inertia[1] > int(getattr(problem, "inertia_offset", 0)):
                solver.release()        # the zero-mode check below factorises on its own
            if res is None or is_unstable(problem, res.x, res.inertia, ctx, wrinkled=True):
                # a wrinkled state that lost stability (or Newton failing on short
                # steps): descend the energy to the stable state nearby, from Newton's
                # equilibrium when it converged (the descent leaves it along the
                # negative-curvature mode)
                solver.release()
                # (after a failed Newton, from its last iterate where its steps were the
                # descent's own: they would be taken again, ~15 factorisations)
                res = descend_after_newton(problem, xg, failed, ctx) if res is None else \
                    descend(problem, res.x, ctx)
                method = "energy-descent"
        return res, method, time.perf_counter() - t0

    # first point (on resume: the checkpointed step, not solved again)
    res, method, dt = solve_at(s, x) if resume is None else resume.first_point(x)
    x = res.x
    while True:
        if branch == "axisymmetric" and method == "energy-descent":
            m0, _ = measure(x)
            add_event({"event": "primary branch lost", "eps_inv": 10.0**s,
                       "wrinkle_number": m0,
                       "note": "Newton failed on the primary branch; the energy descent "
                               "reached a stable state, followed from here on"})
            if monitor_stability and m0 is not None and steps and \
                    steps[-1].branch == "axisymmetric":
                # the descent left the primary branch for wrinkles: that is the onset,
                # bracketed by the last primary step (the loop below rejects such steps
                # longer than onset_resolution)
                ctx.log(f"onset of wrinkling between eps^-1 = {steps[-1].eps_inv:.4g} and "
                        f"{10.0**s:.4g}: the primary branch's Newton failed and the energy "
                        f"descent reached wrinkles, m = {m0}")
                add_event({"event": "onset", "eps_inv": 10.0**s, "critical_m": m0,
                           "bracket_eps_inv": [steps[-1].eps_inv, 10.0**s],
                           "eigenvalues": [], "n_negative": 0, "double": [],
                           "detected": f"by the primary branch's Newton failing: the energy "
                                       f"descent reached a wrinkled state (m = {m0})"})
                x_prev = None    # no secant across the jump onto the wrinkled branch
            branch = "wrinkled"
        stable = None
        if res.inertia is not None:
            stable = res.inertia[1] <= int(getattr(problem, "inertia_offset", 0))
        if branch == "axisymmetric" and monitor_stability and stable is False:
            solver.release()     # the eigen-analysis and the switch factorise on their own
            st = problem_stability(problem, x, ctx, classify=classify,
                                   preferred_m=preferred_m)
            crit = st.switch_mode(preferred_m)
            ev = {"event": "onset", "eps_inv": 10.0**s, "critical_m": crit.m,
                  "bracket_eps_inv": [10.0**s_prev if s_prev is not None else None, 10.0**s],
                  "eigenvalues": [(md.m, md.value) for md in st.modes[:6]],
                  "n_negative": st.n_negative,
                  "double": [len(g) for g in st.multiplets()][:4]}
            ctx.log(f"onset of wrinkling at eps^-1 = {10.0**s:.4g}: {st.n_negative} negative "
                    f"eigenvalue(s), critical m = {crit.m} (lambda = {crit.value:.3e})")
            amp = switch_amplitude_value if switch_amplitude_value is not None else \
                switch_amplitude(problem, x)
            x, r2, info = branch_switch(problem, x, crit, amplitude=amp, ctx=ctx)
            ev.update(info)
            add_event(ev)
            branch, method, stable = "wrinkled", "branch-switch", True
            res = r2
            x_prev = None
        m, amp, slid = wrinkles_of(x)
        rel = getattr(measure, "last_relative", None)
        if slid:
            # no negative pivot was seen, yet the state carries wrinkles: the path passed
            # an imperfect bifurcation (a mesh without the scene's symmetry seeds the
            # critical mode) and Newton followed the branch that opens continuously onto
            # the stable wrinkled state; it is that state from here on
            ev = {"event": "onset", "eps_inv": 10.0**s, "critical_m": m,
                  "bracket_eps_inv": [steps[-1].eps_inv, 10.0**s], "eigenvalues": [],
                  "n_negative": 0, "double": [],
                  "detected": f"by the wrinkle amplitude (m = {m}, {rel:.2e} of the mean "
                              "deflection, " + (f"{amp / amp_primary:.3g}x the last primary "
                                                "step's" if amp_primary else
                                                "none at the last primary step") +
                              "): the path slid onto the wrinkled branch without a "
                              "negative pivot"}
            ctx.log(f"onset of wrinkling between eps^-1 = {steps[-1].eps_inv:.4g} and "
                    f"{10.0**s:.4g}, seen {ev['detected']}")
            add_event(ev)
            branch = "wrinkled"
            x_prev = None        # no secant across the jump onto the wrinkled branch
        if branch == "axisymmetric":
            amp_primary = amp
            slide_seen = False
        if branch == "wrinkled" and steps and steps[-1].branch == "wrinkled" and \
                m != steps[-1].wrinkle_number:
            add_event({"event": "wrinkle number change", "eps_inv": 10.0**s,
                       "from": steps[-1].wrinkle_number, "to": m,
                       "energy_before": steps[-1].energy, "energy_after": problem.energy(x)})
            ctx.log(f"wrinkle number changed {steps[-1].wrinkle_number} -> {m} at "
                    f"eps^-1 = {10.0**s:.4g}")
        step = PathStep(10.0**s, problem.D, problem.energy(x), res.iterations, method, branch,
                        m if branch == "wrinkled" else None, amp if branch == "wrinkled" else None,
                        stable, dt)
        steps.append(step)
        ctx.log(f"eps^-1 = {10.0**s:9.4g}  {branch:12s} {method:15s} it = {res.iterations:3d}  "
                f"m = {step.wrinkle_number}  E = {step.energy:.8e}")
        ctx.step(step, x, PathResume(s, float(h), branch, x_prev, s_prev, res.iterations,
                                     method, getattr(res, "inertia", None)))
        if (s_end - s) * np.sign(h) <= 1e-12:
            break
        h = np.sign(h) * min(abs(h), abs(s_end - s))
        while True:
            s_try = s + h
            if x_prev is not None:
                xg = secant_predictor(x, x_prev, h, s - s_prev)
            elif branch == "wrinkled":
                # first step off a branch switch (no secant yet): tangent predictor
                solver.release()
                xg = x + h * tangent_predictor(problem, x, D_of_eps, s, ctx)
            else:
                xg = x
            try:
                res, method, dt = solve_at(s_try, xg, h)
                past = False
                if branch == "axisymmetric" and monitor_stability and \
                        abs(h) > onset_resolution:
                    # past the onset, seen by the inertia or (a slide) by the wrinkles'
                    # amplitude: either way the onset is bracketed to onset_resolution,
                    # and the wrinkled branch starts with a step no longer than that
                    if method == "energy-descent" or is_unstable(problem, res.x,
                                                                 res.inertia, ctx):
                        past = True
                    elif wrinkles_of(res.x)[2]:
                        past = slide_seen = True
                if past:
                    h *= control.cut
                    ctx.log(f"eps^-1 = {10.0**s_try:.4g} is past the onset; stepping back "
                            f"to bracket it (step {abs(h):.3g} decades)")
                    continue
                break
            except ConvergenceError as exc:
                h *= control.cut
                ctx.log(f"step to eps^-1 = {10.0**s_try:.4g} failed ({exc}); halving to "
                        f"{abs(h):.3g} decades")
                if abs(h) < control.minimum:
                    problem.set_param("D", D_of_eps(10.0**s))
                    raise ConvergenceError(f"bendability continuation stalled at eps^-1 = "
                                           f"{10.0**s:.4g} (step below {control.minimum} "
                                           "decades)",
                                           iterations=getattr(exc, "iterations", None),
                                           residual=getattr(exc, "residual", None),
                                           reached=10.0**s) from exc
        x_prev, s_prev = x, s
        x, s = res.x, s_try
        h = control.next(h, res.iterations)
    return x, steps, events
