"""Newton's method with the exact tangent and a backtracking line search.

Works on any object with the problem protocol (:mod:`fvkfem.numerics.protocol`):
``residual(x)``, ``tangent(x)`` (or ``residual_and_tangent(x)``), ``energy(x)`` (for the
energy line search). Numerics knows the protocol, not the physics. The linear solver
comes from the run's :class:`~fvkfem.numerics.context.SolverContext`; every iteration is
reported to its observers (``on_iteration("newton", ...)``, ``on_state("newton", ...)``).

Line search (``line_search=``):
  'energy' (default): Armijo on the energy, Pi(x + alpha dx) <= Pi(x) + c1 alpha R.dx; used
      only when dx is a descent direction (R.dx < 0, i.e. positive curvature along dx);
      otherwise that step falls back to the residual test (recorded as mode 'residual').
      From a flat start of a clamped-held plate at w0/t ~ 4: 6 iterations vs 26 with
      'residual'. Problems with ``saddle_point = True`` (HHJ) use 'residual' instead.
  'residual': backtrack on ||R||: accept alpha when
      ||R(x + alpha dx)|| <= (1 - c1 alpha) ||R(x)||.
      The Newton step is always a descent direction of ||R||^2, so this also converges to
      unstable equilibria (saddles), which continuation needs.
  None: full steps.
  Cost of a trial point: one residual and one energy, which a problem may evaluate from
  one set of state fields (``FvKProblem`` keeps the fields of the last state, so the
  tangent assembled at the accepted point reuses them too); the full step is tried first
  and, in the quadratic phase, accepted at once.
Convergence: ||R|| <= atol + rtol * max(||R(x0)||, ||F_ext||) (2-norms), or a tiny step
(||dx|| <= stol (1 + ||x||)) together with ||R|| <= 1e3 * (that tolerance), or the
round-off floor just above it (:func:`_newton_floor`).
Failure raises ``fvkfem.errors.ConvergenceError`` (iterations, residual, history; after
``max_iter`` iterations also the last iterate ``x``); a non-finite residual is never
returned. Each iteration's record has the inertia of the tangent it factorised and, with
the energy line search, whether the energy's Armijo test itself accepted the step. A
line search that fails is accepted at its best trial, unless that trial's residual
exceeds :data:`DIVERGED` times the current one (far from the round-off floor): then
Newton stops at once (fail fast).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from fvkfem.errors import ConvergenceError, NumericalError

from .context import SolverContext, context_or_default
from .linear import LinearSolver


#: a failed line search whose best trial has |R| above DIVERGED times the current one (far
#: from the round-off floor) ends the Newton at once instead of continuing from there
DIVERGED = 10.0


@dataclass
class NewtonResult:
    x: np.ndarray
    converged: bool
    iterations: int
    residual_norm: float
    history: list[dict] = field(default_factory=list)   # per iteration
    backend: str = ""
    timings: dict = field(default_factory=dict)          # assembly / factor / solve / total
    inertia: tuple | None = None                         # of the last factorised tangent
    zero_modes: int = 0      # negative pivots accepted as numerically zero eigenvalues

    @property
    def residual_norms(self) -> list[float]:
        return [h["residual"] for h in self.history]

    @property
    def step_sizes(self) -> list[float]:
        return [h["alpha"] for h in self.history if "alpha" in h]


def _norm(r):
    return float(np.linalg.norm(r))


def newton(problem, x0: np.ndarray, ctx: SolverContext | None = None, *,
           rtol: float = 1e-10, atol: float = 1e-13, stol: float = 1e-14,
           max_iter: int = 30, line_search: str | None = "energy", c1: float = 1e-4,
           min_alpha: float = 2.0 ** -12, linear_solver: LinearSolver | None = None,
           callback: Callable[[int, dict], None] | None = None,
           force_scale: float | None = None) -> NewtonResult:
    """Solve residual(x) = 0 from x0. Raises ConvergenceError on failure.

    ``linear_solver``: a handle to reuse (e.g. across load steps, keeping PARDISO's
    symbolic analysis); default a new one from ``ctx``.
    """
    t_start = time.perf_counter()
    ctx = context_or_default(ctx)
    solver = linear_solver if linear_solver is not None else ctx.linear_solver()
    x = np.array(x0, dtype=float, copy=True)
    tim = {"assembly": 0.0, "factor": 0.0, "solve": 0.0, "line_search": 0.0}

    t0 = time.perf_counter()
    if hasattr(problem, "residual_and_tangent"):
        r, K = problem.residual_and_tangent(x)
    else:
        r, K = problem.residual(x), problem.tangent(x)
    tim["assembly"] += time.perf_counter() - t0
    rn = _norm(r)
    if not np.isfinite(rn):
        raise ConvergenceError("non-finite residual at the initial state", iterations=0,
                               residual=rn)
    if force_scale is None:
        force_scale = 0.0
        if hasattr(problem, "external_force"):
            force_scale = _norm(problem.external_force())
    tol = atol + rtol * max(rn, force_scale)
    history = [{"iteration": 0, "residual": rn}]
    if callback:
        callback(0, history[-1])
    ctx.iteration("newton", 0, history[-1])
    ctx.state("newton", problem, x)
    inertia = None
    if line_search == "energy" and getattr(problem, "saddle_point", False):
        line_search = "residual"    # mixed (HHJ) Lagrangian: a saddle, not a merit function
    use_energy = line_search == "energy"
    e = problem.energy(x) if use_energy else None

    for it in range(1, max_iter + 1):
        if rn <= tol:
            return NewtonResult(x, True, it - 1, rn, history, solver.backend,
                                _finish(tim, t_start), inertia)
        t0 = time.perf_counter()
        try:
            fac = solver.factorize(K)
            tim["factor"] += time.perf_counter() - t0
            t0 = time.perf_counter()
            dx = -fac.solve(r)
            tim["solve"] += time.perf_counter() - t0
        except NumericalError as exc:
            raise ConvergenceError(f"Newton: linear solve failed at iteration {it}: {exc}",
                                   iterations=it, residual=rn, history=history) from exc
        inertia = fac.inertia

        t0 = time.perf_counter()
        alpha, x_new, r_new, rn_new, e_new, mode = 1.0, None, None, np.inf, None, "full"
        armijo = False
        if line_search is None:
            x_new = x + dx
            r_new = problem.residual(x_new)
            rn_new = _norm(r_new)
        else:
            slope = float(r @ dx)
            energy_mode = use_energy and slope < 0
            mode = "energy" if energy_mode else "residual"
            best = None
            while True:
                xt = x + alpha * dx
                rt = problem.residual(xt)
                rnt = _norm(rt)
                ok = np.isfinite(rnt)
                if ok and energy_mode:
                    et = problem.energy(xt)
                    ok = armijo = np.isfinite(et) and et <= e + c1 * alpha * slope
                    # near convergence the energy change falls below the round-off of the
                    # energy itself (pre-stress energy >> its variation): judge by residual
                    if not ok and np.isfinite(et) and \
                            abs(alpha * slope) <= 1e-9 * max(abs(e), 1e-300):
                        ok = rnt <= (1.0 - c1 * alpha) * rn
                elif ok:
                    et = None
                    ok = rnt <= (1.0 - c1 * alpha) * rn
                if np.isfinite(rnt) and (best is None or rnt < best[2]):
                    best = (alpha, xt, rnt, rt, et)
                if ok:
                    x_new, r_new, rn_new, e_new = xt, rt, rnt, et
                    break
                alpha *= 0.5
                if alpha < min_alpha:
                    if best is None:
                        raise ConvergenceError("Newton: residual non-finite along the whole "
                                               "search direction", iterations=it, residual=rn,
                                               history=history)
                    if best[2] > DIVERGED * rn and rn > 1e3 * tol:
                        # even a 2^-12 fraction of the step raises |R| many times over: the
                        # direction is not a Newton direction (a near-singular tangent, e.g.
                        # an unstable branch passing a bifurcation). Going on from there
                        # was seen to cost 8 more iterations at |R| 1e3 times the start's.
                        raise ConvergenceError(
                            f"Newton: no fraction of the step lowers |R| (best "
                            f"{best[2]:.3e} against {rn:.3e} at iteration {it}; a "
                            "near-singular tangent?)", iterations=it, residual=rn,
                            history=history)
                    alpha, x_new, rn_new, r_new, e_new = best
                    mode += "-failed"
                    break
        tim["line_search"] += time.perf_counter() - t0
        if not np.isfinite(rn_new):
            raise ConvergenceError("Newton: non-finite residual", iterations=it, residual=rn,
                                   history=history)
        step = alpha * _norm(dx)
        x = x_new
        r = r_new
        rn = rn_new
        if use_energy:
            e = e_new if e_new is not None else problem.energy(x)
        rec = {"iteration": it, "residual": rn, "alpha": alpha, "step": step, "mode": mode,
               "inertia": None if inertia is None else tuple(int(v) for v in inertia)}
        if use_energy:
            rec["energy"] = e
            # accepted by the energy's Armijo test itself (not by the residual fallback,
            # not a failed search): a step :func:`~fvkfem.numerics.descent.minimize_energy`
            # takes too where the tangent is positive definite (see descend_after_newton)
            rec["armijo"] = bool(armijo and mode == "energy")
        history.append(rec)
        if callback:
            callback(it, rec)
        ctx.iteration("newton", it, rec)
        if rn <= tol or (step <= stol * (1.0 + _norm(x)) and rn <= 1e3 * tol) or \
                _newton_floor(history, tol):
            return NewtonResult(x, True, it, rn, history, solver.backend,
                                _finish(tim, t_start), inertia)
        t0 = time.perf_counter()
        K = problem.tangent(x)
        tim["assembly"] += time.perf_counter() - t0
        ctx.state("newton", problem, x)

    raise ConvergenceError(f"Newton did not converge in {max_iter} iterations "
                           f"(|R| = {rn:.3e}, tol {tol:.3e})", iterations=max_iter, residual=rn,
                           history=history, x=x, c1=c1)


def _newton_floor(history: list[dict], tol: float, window: int = 4) -> bool:
    """The residual has reached its round-off floor just above ``tol``: within 100·tol for
    the last ``window`` iterations and not halved over them (a near-singular tangent, e.g.
    the pattern-rotation mode of a wrinkled state, keeps Newton from the last digits).
    The accepted record is marked ``"floor": True``."""
    res = [h["residual"] for h in history]
    if len(res) < window + 1:
        return False
    recent = res[-window:]
    if max(recent) <= 100.0 * tol and min(recent) > 0.5 * res[-window - 1]:
        history[-1]["floor"] = True
        return True
    return False


def _finish(tim, t_start):
    tim = dict(tim)
    tim["total"] = time.perf_counter() - t_start
    return tim



