"""Parameter continuation: natural-parameter and pseudo-arclength (pacopy-like).

The solvers act on a small protocol, not on the physics::

    class ContinuationProblem(Protocol):
        def residual(self, x, lam) -> ndarray          # F(x, λ)
        def solve_jacobian(self, x, lam, rhs) -> ndarray  # (∂F/∂x)^{-1} rhs, may cache
        def d_lambda_residual(self, x, lam) -> ndarray  # ∂F/∂λ
        def norm(self, r) -> float                     # optional; default 2-norm

Output goes through a callback ``callback(step, x, lam, info)``; it may return True to stop.
Failures raise :class:`fvkfem.errors.ConvergenceError` carrying iterations and residuals.

Pseudo-arclength (Keller): with the unit tangent (ẋ, λ̇) at the last point, solve

    F(x, λ) = 0,    ẋ·(x − x₀) + λ̇ (λ − λ₀) − Δs = 0

by Newton with block elimination (two solves with ∂F/∂x per iteration), so only the
problem's own linear solver is needed; folds in λ are passed without special treatment.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

import numpy as np

from fvkfem.errors import ConvergenceError


class ContinuationProblem(Protocol):  # pragma: no cover - typing only
    def residual(self, x: np.ndarray, lam: float) -> np.ndarray: ...
    def solve_jacobian(self, x: np.ndarray, lam: float, rhs: np.ndarray) -> np.ndarray: ...
    def d_lambda_residual(self, x: np.ndarray, lam: float) -> np.ndarray: ...


Callback = Callable[[int, np.ndarray, float, dict], Any]


@dataclass
class StepControl:
    """Adaptive step rule: grow after easy steps, shrink after failures."""

    initial: float
    minimum: float
    maximum: float
    target_iterations: int = 4
    grow: float = 1.5
    shrink: float = 0.5

    def next(self, h: float, iterations: int) -> float:
        if iterations <= self.target_iterations - 1:
            h *= self.grow
        elif iterations > self.target_iterations + 2:
            h *= max(self.shrink, 0.7)
        return float(np.clip(abs(h), self.minimum, self.maximum)) * np.sign(h or 1.0)


@dataclass
class BranchPoint:
    """One converged point of a continuation path."""

    lam: float
    x: np.ndarray
    iterations: int
    residual: float
    info: dict = field(default_factory=dict)


def _norm(problem: Any, r: np.ndarray) -> float:
    f = getattr(problem, "norm", None)
    return float(f(r)) if f is not None else float(np.linalg.norm(r))


def newton_corrector(problem: ContinuationProblem, x: np.ndarray, lam: float, *,
                     tol: float = 1e-10, max_iter: int = 12) -> tuple[np.ndarray, int, float]:
    """Plain Newton on F(·, λ) = 0 at fixed λ; returns (x, iterations, final residual)."""
    x = np.array(x, dtype=float, copy=True)
    r = problem.residual(x, lam)
    r0 = max(_norm(problem, r), 1e-300)
    history = [r0]
    for it in range(1, max_iter + 1):
        x -= problem.solve_jacobian(x, lam, r)
        r = problem.residual(x, lam)
        rn = _norm(problem, r)
        history.append(rn)
        if not np.isfinite(rn):
            break
        if rn <= tol * max(1.0, r0) or rn <= tol:
            return x, it, rn
    raise ConvergenceError(f"Newton corrector did not converge at lambda={lam:g}",
                           iterations=len(history) - 1, residual=history[-1],
                           history=history)


def natural_parameter(problem: ContinuationProblem, x0: np.ndarray, lam0: float,
                      lam_end: float, *, step: StepControl, callback: Callback | None = None,
                      tol: float = 1e-10, max_steps: int = 1000,
                      corrector: Callable[..., tuple[np.ndarray, int, float]] | None = None,
                      log_scale: bool = False) -> list[BranchPoint]:
    """March λ from ``lam0`` to ``lam_end`` with a secant predictor and adaptive steps.

    ``log_scale`` steps in log λ (for bendability over decades: Δ log10 ε⁻¹).
    ``corrector(problem, x, lam) -> (x, iterations, residual)`` defaults to Newton.
    """
    corr = corrector or (lambda p, x, l: newton_corrector(p, x, l, tol=tol))
    tr = (np.log10 if log_scale else (lambda v: v))
    itr = ((lambda s: 10.0 ** s) if log_scale else (lambda s: s))
    s, s_end = float(tr(lam0)), float(tr(lam_end))
    direction = np.sign(s_end - s) or 1.0
    x, its, res = corr(problem, x0, itr(s))
    path = [BranchPoint(itr(s), x.copy(), its, res)]
    if callback and callback(0, x, itr(s), {"iterations": its, "residual": res}):
        return path
    h = direction * abs(step.initial)
    x_prev, s_prev = None, None
    for k in range(1, max_steps + 1):
        if (s_end - s) * direction <= 1e-14 * max(1.0, abs(s_end)):
            break
        h = direction * min(abs(h), abs(s_end - s))
        while True:
            s_try = s + h
            if x_prev is not None:  # secant predictor
                x_pred = x + (x - x_prev) * (h / (s - s_prev))
            else:
                x_pred = x
            try:
                x_new, its, res = corr(problem, x_pred, itr(s_try))
                break
            except ConvergenceError:
                h *= step.shrink
                if abs(h) < step.minimum:
                    raise ConvergenceError(
                        f"continuation step fell below the minimum {step.minimum:g} at "
                        f"lambda={itr(s):g}", iterations=k, residual=None)
        x_prev, s_prev = x, s
        x, s = x_new, s_try
        path.append(BranchPoint(itr(s), x.copy(), its, res))
        if callback and callback(k, x, itr(s), {"iterations": its, "residual": res}):
            break
        h = direction * abs(step.next(h, its))
    return path


def _tangent(problem: ContinuationProblem, x: np.ndarray, lam: float,
             previous: tuple[np.ndarray, float] | None) -> tuple[np.ndarray, float]:
    """Unit tangent of the branch: F_x ẋ + F_λ λ̇ = 0, oriented like ``previous``."""
    z = problem.solve_jacobian(x, lam, problem.d_lambda_residual(x, lam))
    xd, ld = -z, 1.0
    nrm = np.sqrt(xd @ xd + ld * ld)
    xd, ld = xd / nrm, ld / nrm
    if previous is not None and (xd @ previous[0] + ld * previous[1]) < 0:
        xd, ld = -xd, -ld
    return xd, ld


def pseudo_arclength(problem: ContinuationProblem, x0: np.ndarray, lam0: float, *,
                     step: StepControl, lam_bounds: tuple[float, float],
                     callback: Callback | None = None, tol: float = 1e-10,
                     max_steps: int = 500, max_iter: int = 10,
                     direction: float = 1.0) -> list[BranchPoint]:
    """Keller pseudo-arclength continuation until λ leaves ``lam_bounds``.

    The first tangent is oriented so that λ̇ has the sign of ``direction``. Each point's
    ``info`` holds the tangent's λ-component ``lam_dot``: a sign change marks a fold.
    """
    x, its, res = newton_corrector(problem, x0, lam0, tol=tol)
    lam = lam0
    xd, ld = _tangent(problem, x, lam, None)
    if ld * direction < 0:
        xd, ld = -xd, -ld
    path = [BranchPoint(lam, x.copy(), its, res, {"lam_dot": ld})]
    if callback and callback(0, x, lam, path[-1].info):
        return path
    h = abs(step.initial)
    for k in range(1, max_steps + 1):
        while True:
            xp, lp = x + h * xd, lam + h * ld
            try:
                xn, ln, its, res = _arclength_newton(problem, xp, lp, x, lam, xd, ld, h,
                                                     tol=tol, max_iter=max_iter)
                break
            except ConvergenceError:
                h *= step.shrink
                if h < step.minimum:
                    raise ConvergenceError(
                        f"arclength step fell below the minimum {step.minimum:g} at "
                        f"lambda={lam:g}", iterations=k, residual=None)
        xd, ld = _tangent(problem, xn, ln, (xd, ld))
        x, lam = xn, ln
        path.append(BranchPoint(lam, x.copy(), its, res, {"lam_dot": ld}))
        if callback and callback(k, x, lam, path[-1].info):
            break
        if not (lam_bounds[0] <= lam <= lam_bounds[1]):
            break
        h = abs(step.next(h, its))
    return path


def _arclength_newton(problem, x, lam, x0, lam0, xd, ld, ds, *, tol, max_iter):
    """Newton on the bordered system by block elimination (Keller 1977)."""
    history: list[float] = []
    step_norm, xnorm = np.inf, 1.0
    for it in range(1, max_iter + 1):
        F = problem.residual(x, lam)
        g = xd @ (x - x0) + ld * (lam - lam0) - ds
        rn = _norm(problem, F) + abs(g)
        history.append(rn)
        if not np.isfinite(rn):
            break
        if it > 1 and (rn <= tol * max(1.0, history[0]) or step_norm <= tol * (1.0 + xnorm)):
            return x, lam, it - 1, rn
        a = problem.solve_jacobian(x, lam, F)
        b = problem.solve_jacobian(x, lam, problem.d_lambda_residual(x, lam))
        denom = ld - xd @ b
        if abs(denom) < 1e-14:
            break
        dlam = (g - xd @ a) / denom
        dx = a - b * dlam  # F_x dx = -F - F_λ dlam  with sign folded into the update
        x = x - dx
        lam = lam - dlam
        step_norm = float(np.sqrt(dx @ dx + dlam * dlam))
        xnorm = float(np.sqrt(x @ x + lam * lam))
    raise ConvergenceError("pseudo-arclength corrector did not converge",
                           iterations=len(history), residual=history[-1] if history else None,
                           history=history)
