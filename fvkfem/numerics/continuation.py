"""Parameter continuation: the building blocks and the natural-parameter driver.

Drivers act on the problem protocol (:mod:`fvkfem.numerics.protocol`: ``residual(x)``,
``tangent(x)``, ``get_param/set_param``, ``d_residual_d_param(x, name)``, ``energy``),
take the run's :class:`~fvkfem.numerics.context.SolverContext` and report through its
observers. The three drivers of fvkfem:

* :func:`natural_parameter` (here) — march one parameter to a target, Newton at each
  value from the secant predictor, steps cut on failure and grown on success (load
  stepping; :func:`equilibrium` falls back to it in ``load_factor``);
* :func:`fvkfem.numerics.arclength.pseudo_arclength` — Keller's pseudo-arclength in one
  parameter, passing folds (loads: pressure, pre-tension);
* :func:`fvkfem.numerics.bendability.bendability_path` — log steps in ε⁻¹ with onset
  bracketing, branch switching and the wrinkled branch followed.

Building blocks shared by them: :class:`StepControl` (adaptive steps),
:func:`secant_predictor`, :class:`ParameterView` (a problem as F(σy, λ(μ)) on a scaled
range, the ContinuationProblem protocol below), the bordered corrector
:func:`arclength_corrector` and :func:`branch_tangent`, and :func:`fold_estimate`.

ContinuationProblem protocol (what :class:`ParameterView` provides)::

    residual(y, mu) -> ndarray              # F(y, μ)
    solve_jacobian(y, mu, rhs) -> ndarray   # (∂F/∂y)^{-1} rhs, factorisation cached
    d_lambda_residual(y, mu) -> ndarray     # ∂F/∂μ
    norm(r) -> float                        # relative to a force scale

Pseudo-arclength (Keller): with the unit tangent (ẏ, μ̇) at the last point, solve

    F(y, μ) = 0,    ẏ·(y − y₀) + μ̇ (μ − μ₀) − Δs = 0

by Newton with block elimination (two solves with ∂F/∂y per iteration), so only the
problem's own linear solver is needed; folds in μ are passed without special treatment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from fvkfem.errors import ConvergenceError

from .context import SolverContext, context_or_default
from .newton import NewtonResult, newton


# ----------------------------------------------------------------------- step control
@dataclass
class StepControl:
    """Adaptive step rule: grow after easy steps, shrink after hard ones, cut on failure.

    After a converged step of ``iterations`` corrector iterations: |h| × ``grow`` if
    iterations <= ``grow_at``, × ``shrink`` if iterations > ``shrink_at``; |h| is kept
    <= ``maximum`` and (``floor``) >= ``minimum``. A failed step is multiplied by
    ``cut``; a driver stops when a cut step falls below ``minimum`` or after ``max_cuts``
    consecutive failures (fail fast: a hopeless step is not halved for minutes).
    """

    initial: float
    minimum: float
    maximum: float
    grow_at: int = 3
    shrink_at: int = 6
    grow: float = 1.5
    shrink: float = 0.7
    cut: float = 0.5
    floor: bool = True
    max_cuts: int = 10

    def next(self, h: float, iterations: int) -> float:
        a = abs(h)
        if iterations <= self.grow_at:
            a *= self.grow
        elif iterations > self.shrink_at:
            a *= self.shrink
        a = min(a, self.maximum)
        if self.floor:
            a = max(a, self.minimum)
        return float(a) * (1.0 if h >= 0 else -1.0)


def secant_predictor(x: np.ndarray, x_prev: np.ndarray, step: float,
                     previous_step: float) -> np.ndarray:
    """x + (h/h_prev)(x − x_prev): the secant extrapolation of the last two points."""
    return x + (step / previous_step) * (x - x_prev)


# ----------------------------------------------------------------------- parameter view
@dataclass(frozen=True)
class ParameterRange:
    """λ(μ) on μ ∈ [0, 1]: λ₀ + μ(λ₁ − λ₀) (linear) or λ₀ (λ₁/λ₀)^μ (log spacing)."""

    lam0: float
    lam1: float
    log_spacing: bool = False

    def lam(self, mu: float) -> float:
        if self.log_spacing:
            return self.lam0 * (self.lam1 / self.lam0) ** mu
        return self.lam0 + mu * (self.lam1 - self.lam0)

    def dlam(self, mu: float) -> float:
        if self.log_spacing:
            return self.lam(mu) * math.log(self.lam1 / self.lam0)
        return self.lam1 - self.lam0


class ParameterView:
    """A problem as F(σ y, λ(μ)) in the ContinuationProblem protocol.

    ``name``: the problem parameter; ``range``: λ(μ) (default: μ is λ itself);
    ``sigma``: state scale, x = σ y, so that an arclength weighs state and parameter
    alike; ``scale``: the force that makes ``norm`` relative (default the problem's
    ``force_scale()`` now). The tangent's factorisation is cached for the last (y, μ);
    ``inertia`` is that of the last factorisation.
    """

    def __init__(self, problem: Any, name: str, ctx: SolverContext | None = None, *,
                 range: ParameterRange | None = None, sigma: float = 1.0,
                 scale: float | None = None):
        problem.get_param(name)
        self.problem, self.name, self.range = problem, name, range
        self.sigma = float(sigma)
        self.scale = float(problem.force_scale() if scale is None else scale)
        self.solver = context_or_default(ctx).linear_solver()
        self._key: tuple | None = None
        self._fac = None

    def lam(self, mu: float) -> float:
        return self.range.lam(mu) if self.range is not None else float(mu)

    def _set(self, mu: float) -> None:
        v = self.lam(mu)
        if self.problem.get_param(self.name) != v:
            self.problem.set_param(self.name, v)

    def residual(self, y: np.ndarray, mu: float) -> np.ndarray:
        self._set(mu)
        return self.problem.residual(self.sigma * y)

    def solve_jacobian(self, y: np.ndarray, mu: float, rhs: np.ndarray) -> np.ndarray:
        self._set(mu)
        if self._key is None or self._key[0] != mu or not np.array_equal(self._key[1], y):
            self._fac = self.solver.factorize(self.problem.tangent(self.sigma * y))
            self._key = (mu, np.array(y, copy=True))
        return self._fac.solve(rhs) / self.sigma

    def d_lambda_residual(self, y: np.ndarray, mu: float) -> np.ndarray:
        self._set(mu)
        d = self.problem.d_residual_d_param(self.sigma * y, self.name)
        return d if self.range is None else self.range.dlam(mu) * d

    def energy(self, y: np.ndarray, mu: float) -> float:
        self._set(mu)
        return float(self.problem.energy(self.sigma * y))

    def norm(self, r: np.ndarray) -> float:
        return float(np.linalg.norm(r)) / self.scale

    @property
    def inertia(self) -> tuple | None:
        return None if self._fac is None else getattr(self._fac, "inertia", None)


def _norm(view: Any, r: np.ndarray) -> float:
    f = getattr(view, "norm", None)
    return float(f(r)) if f is not None else float(np.linalg.norm(r))


# ----------------------------------------------------------------------- arclength pieces
def branch_tangent(view: Any, y: np.ndarray, mu: float,
                   previous: tuple[np.ndarray, float] | None) -> tuple[np.ndarray, float]:
    """Unit tangent of the branch: F_y ẏ + F_μ μ̇ = 0, oriented like ``previous``."""
    z = view.solve_jacobian(y, mu, view.d_lambda_residual(y, mu))
    yd, md = -z, 1.0
    nrm = np.sqrt(yd @ yd + md * md)
    yd, md = yd / nrm, md / nrm
    if previous is not None and (yd @ previous[0] + md * previous[1]) < 0:
        yd, md = -yd, -md
    return yd, md


def arclength_corrector(view: Any, y: np.ndarray, mu: float, y0: np.ndarray, mu0: float,
                        yd: np.ndarray, md: float, ds: float, *, tol: float,
                        max_iter: int) -> tuple[np.ndarray, float, int, float]:
    """Newton on the bordered system by block elimination (Keller 1977).

    Returns (y, μ, iterations, residual); ConvergenceError carries the history.
    """
    history: list[float] = []
    step_norm, ynorm = np.inf, 1.0
    for it in range(1, max_iter + 1):
        F = view.residual(y, mu)
        g = yd @ (y - y0) + md * (mu - mu0) - ds
        rn = _norm(view, F) + abs(g)
        history.append(rn)
        if not np.isfinite(rn):
            break
        if it > 1 and (rn <= tol * max(1.0, history[0]) or step_norm <= tol * (1.0 + ynorm)):
            return y, mu, it - 1, rn
        a = view.solve_jacobian(y, mu, F)
        b = view.solve_jacobian(y, mu, view.d_lambda_residual(y, mu))
        denom = md - yd @ b
        if abs(denom) < 1e-14:
            break
        dmu = (g - yd @ a) / denom
        dy = a - b * dmu  # F_y dy = -F - F_μ dμ  with sign folded into the update
        y = y - dy
        mu = mu - dmu
        step_norm = float(np.sqrt(dy @ dy + dmu * dmu))
        ynorm = float(np.sqrt(y @ y + mu * mu))
    raise ConvergenceError("pseudo-arclength corrector did not converge",
                           iterations=len(history), residual=history[-1] if history else None,
                           history=history)


def fold_estimate(mu_a: float, mu_b: float, md_a: float, md_b: float, ds: float) -> float:
    """μ at the fold between two points: extremum of the cubic Hermite μ(s) on [0, Δs]
    with end values μ_a, μ_b and end slopes md_a, md_b (which differ in sign)."""
    # μ(t) = h00 μa + h10 ds md_a + h01 μb + h11 ds md_b, t in [0, 1]
    a0, a1 = ds * md_a, ds * md_b
    # derivative: c2 t² + c1 t + c0
    c2 = 6 * mu_a + 3 * a0 - 6 * mu_b + 3 * a1
    c1 = -6 * mu_a - 4 * a0 + 6 * mu_b - 2 * a1
    c0 = a0
    roots = np.roots([c2, c1, c0]) if abs(c2) > 1e-300 else np.array([-c0 / c1])
    t = [float(r.real) for r in np.atleast_1d(roots) if abs(r.imag) < 1e-12 and 0 <= r.real <= 1]
    if not t:
        return mu_a if md_a * (mu_a - mu_b) > 0 else mu_b
    tt = t[0]
    h00, h10 = 2 * tt**3 - 3 * tt**2 + 1, tt**3 - 2 * tt**2 + tt
    h01, h11 = -2 * tt**3 + 3 * tt**2, tt**3 - tt**2
    return h00 * mu_a + h10 * a0 + h01 * mu_b + h11 * a1


# ----------------------------------------------------------------------- natural parameter
@dataclass
class NaturalPathResult:
    """The end of a natural-parameter march: state, accepted steps, Newton results."""

    x: np.ndarray
    steps: list[dict]           # accepted steps: param value, newton iterations
    newton: list[NewtonResult] = field(default_factory=list)
    rejected: int = 0

    @property
    def iterations(self) -> int:
        return sum(r.iterations for r in self.newton)


def natural_parameter(problem: Any, x0: np.ndarray, ctx: SolverContext | None = None, *,
                      param: str = "load_factor", target: float = 1.0,
                      start: float | None = None, first_step: float | None = None,
                      min_step: float = 1e-6, grow: float = 2.0, max_steps: int = 200,
                      predictor: bool = True, log_spacing: bool = False,
                      **newton_kw) -> NaturalPathResult:
    """Ramp ``param`` from ``start`` (default: current value) to ``target``.

    Tries the full increment first (or ``first_step``); when Newton fails the increment
    is cut by half (down to ``min_step`` times |target − start|), after a success it
    grows by ``grow``. With ``predictor`` each Newton solve starts from the secant
    extrapolation of the last two accepted states (falling back to the last state when
    that Newton fails). ``log_spacing``: steps (and ``first_step``) in ln(param), for a
    positive parameter spanning decades (a bending modulus). Every accepted step goes to
    ``ctx``'s observers (``on_step(info, x, None)``, ``info[param]`` the value). The
    problem's parameter is left at the last accepted value (= target on success).
    """
    ctx = context_or_default(ctx)
    p0 = problem.get_param(param) if start is None else float(start)
    if log_spacing:
        if not (p0 > 0 and target > 0):
            raise ValueError(f"log spacing needs positive values of {param!r} "
                             f"({p0:g} -> {target:g})")
        value, p0, target_v, target = math.exp, math.log(p0), target, math.log(target)
    else:
        value, target_v = (lambda q: q), target
    span = target - p0
    x = np.array(x0, dtype=float, copy=True)
    solver = newton_kw.pop("linear_solver", None) or ctx.linear_solver()
    if span == 0:
        problem.set_param(param, target_v)
        res = newton(problem, x, ctx, linear_solver=solver, **newton_kw)
        return NaturalPathResult(res.x, [{param: target_v, "iterations": res.iterations}],
                                 [res])
    control = StepControl(initial=abs(span) if first_step is None else abs(first_step),
                          minimum=min_step * abs(span), maximum=math.inf,
                          grow_at=10**9, grow=grow, cut=0.5, floor=False)
    dp = math.copysign(control.initial, span)
    p = p0
    x_prev, p_prev = None, None
    steps: list[dict] = []
    results: list[NewtonResult] = []
    rejected = 0
    cuts = 0
    for _ in range(max_steps):
        trial = p + dp
        if (trial - target) * np.sign(span) > 0:
            trial = target
        problem.set_param(param, target_v if trial == target else value(trial))
        starts = [x]
        if predictor and x_prev is not None and p != p_prev:
            starts.insert(0, secant_predictor(x, x_prev, trial - p, p - p_prev))
        res, exc = None, None
        for xs in starts:
            try:
                res = newton(problem, xs, ctx, linear_solver=solver, **newton_kw)
                break
            except ConvergenceError as e:
                exc = e
        if res is None:
            rejected += 1
            cuts += 1
            dp *= control.cut
            if abs(dp) < control.minimum or cuts > control.max_cuts:
                problem.set_param(param, value(p))
                raise ConvergenceError(f"load stepping in {param!r} stalled at "
                                       f"{value(p):.6g} (target {target_v:.6g}): {exc}",
                                       iterations=exc.iterations, residual=exc.residual,
                                       param=param, reached=value(p), steps=steps) from exc
            continue
        cuts = 0
        x_prev, p_prev = x, p
        x, p = res.x, trial
        results.append(res)
        info = {param: target_v if p == target else value(p), "iterations": res.iterations,
                "residual": res.residual_norm}
        steps.append(info)
        ctx.step(info, x, None)
        if p == target:
            return NaturalPathResult(x, steps, results, rejected)
        dp = control.next(dp, res.iterations)
    problem.set_param(param, value(p))
    raise ConvergenceError(f"load stepping in {param!r}: {max_steps} steps did not reach "
                           f"{target_v}", param=param, reached=value(p), steps=steps)


def equilibrium(problem: Any, x0: np.ndarray, ctx: SolverContext | None = None, *,
                max_iter: int = 30) -> NewtonResult | NaturalPathResult:
    """Newton with the exact tangent; on failure, load stepping in ``load_factor``."""
    ctx = context_or_default(ctx)
    try:
        return newton(problem, x0, ctx, max_iter=max_iter)
    except ConvergenceError as exc:
        ctx.log(f"Newton from the initial state failed ({exc}); load stepping")
        return natural_parameter(problem, x0, ctx, param="load_factor", target=1.0)
