"""Energy descent to a stable equilibrium (a local minimum of the energy).

* :func:`minimize_energy` — shifted (Levenberg-Marquardt) Newton: factorise K + μM with an
  inertia-revealing backend, raise μ until K + μM is positive definite, Armijo on the
  energy; saddles are left along the lowest-curvature eigenvector; converged only where
  K itself is positive definite (or its negative pivots are numerically zero symmetry
  modes, :func:`fvkfem.numerics.eigen.zero_modes`).
* :func:`descend` — the same with a residual tolerance above round-off, the way branch
  switches and lost primary branches use it.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np
import scipy.sparse.linalg as spla

from fvkfem.errors import ConvergenceError, NumericalError

from .context import SolverContext, context_or_default
from .eigen import lowest_eigenpairs, stiffness_scale, zero_modes
from .newton import NewtonResult, _finish, _norm


#: :func:`minimize_energy`'s default stagnation window
STALL_WINDOW = 25

#: :func:`descend`'s tolerance: relative to max(|R(x0)|, |F_ext|), and absolute in units of
#: the problem's force scale
DESCENT_RTOL, DESCENT_ATOL = 1e-7, 1e-9


def minimize_energy(problem, x0: np.ndarray, ctx: SolverContext | None = None, *,
                    rtol: float = 1e-10, atol: float = 1e-13, max_iter: int = 200,
                    metric=None, shift0: float | None = None, c1: float = 1e-4,
                    callback: Callable[[int, dict], None] | None = None,
                    stall_window: int = STALL_WINDOW, history0: list[dict] | None = None,
                    on_state: Callable[[np.ndarray, list[dict], float], None] | None = None
                    ) -> NewtonResult:
    """Shifted (Levenberg-Marquardt) Newton that descends the energy to a local *minimum*.

    Each step factorises K + mu M (M: ``metric``, default ``problem.mass_matrix()``) with
    PARDISO's LDL^T and raises mu until the inertia shows no negative pivot (beyond
    ``problem.inertia_offset``), so the step -(K + mu M)^-1 R is a descent direction even
    where K is indefinite (near the wrinkling onset, or from an unstable axisymmetric
    state); directions of negative curvature are amplified, so saddles are escaped.
    Energy Armijo backtracking; mu shrinks by 4 after a full step and grows by 4 after a
    failed line search. Converged when ||R|| <= atol + rtol max(||R0||, ||F||) *and* K
    itself is positive definite (a stable equilibrium); ``result.inertia`` reports it.
    Needs a backend with inertia (PARDISO) and a non-saddle problem (Morley).
    Raises ConvergenceError after ``max_iter`` steps. Iterations go to ``ctx``'s
    observers (``on_iteration("descent", ...)``).

    ``history0``: the records of steps already taken to ``x0`` that this descent would
    itself have taken from ``history0[0]``'s state (:func:`descend_after_newton`): the
    tolerance is then relative to that state's residual, the stagnation window and the
    iteration count include them, and ``max_iter`` counts them too.

    ``on_state(x, history, shift)``: called after every accepted step with the new state,
    the records so far and the shift the next step starts from: what a later call needs
    to continue exactly (``x0=x, history0=history, shift0=shift``; checkpoints of a long
    descent). ``callback(iteration, record)`` gets the record only.
    """
    if getattr(problem, "saddle_point", False):
        raise NotImplementedError("minimize_energy needs an energy (not a mixed Lagrangian)")
    t_start = time.perf_counter()
    ctx = context_or_default(ctx)
    solver = ctx.linear_solver()
    if not solver.has_inertia:
        raise NumericalError("minimize_energy needs a linear backend with inertia (PARDISO, "
                             f"pypardiso); this run uses {solver.backend!r}")
    M = problem.mass_matrix() if metric is None else metric
    offset = int(getattr(problem, "inertia_offset", 0))
    x = np.array(x0, dtype=float, copy=True)
    r, K = problem.residual_and_tangent(x)
    e = problem.energy(x)
    rn = _norm(r)
    fs = _norm(problem.external_force()) if hasattr(problem, "external_force") else 0.0
    kscale = stiffness_scale(K, M)
    mu_min = 1e-12 * kscale
    mu = 0.0 if shift0 is None else shift0
    if history0:
        tol = atol + rtol * max(float(history0[0]["residual"]), fs)
        history = [dict(h, shift=0.0) for h in history0]
        history[-1].update(residual=rn, energy=e)
        done = len(history0) - 1
    else:
        tol = atol + rtol * max(rn, fs)
        history = [{"iteration": 0, "residual": rn, "energy": e, "shift": mu}]
        ctx.iteration("descent", 0, history[-1])
        done = 0
    tim = {"assembly": 0.0, "factor": 0.0, "solve": 0.0, "line_search": 0.0}
    inertia = None
    for it in range(done + 1, max_iter + 1):
        if rn <= tol:
            # stationary: a minimum if K itself is positive definite, else a saddle
            t0 = time.perf_counter()
            fac0 = solver.factorize(K)
            tim["factor"] += time.perf_counter() - t0
            inertia = fac0.inertia
            if inertia[1] <= offset:
                return NewtonResult(x, True, it - 1, rn, history, solver.backend,
                                    _finish(tim, t_start), inertia)
            nz = zero_modes(K, M, inertia[1] - offset, kscale, ctx, offset=offset)
            if nz:
                # e.g. the rotation of a wrinkle pattern (a Goldstone mode of the broken
                # rotational symmetry): an exact zero eigenvalue whose pivot may come out
                # negative by round-off; the state is marginally, not truly, unstable
                return NewtonResult(x, True, it - 1, rn, history, solver.backend,
                                    _finish(tim, t_start), inertia, zero_modes=nz)
            x, e, moved = _escape_saddle(problem, x, e, K, M, ctx)
            if not moved:
                raise ConvergenceError("minimize_energy: stuck at a saddle point",
                                       iterations=it, residual=rn, history=history,
                                       inertia=inertia, x=x)
            r, K = problem.residual_and_tangent(x)
            rn = _norm(r)
            mu = max(mu, 1e-6 * kscale)
            history.append({"iteration": it, "residual": rn, "energy": e, "shift": mu,
                            "mode": "negative-curvature"})
            # observers see saddle escapes too: a series of them (an eigen solve and up
            # to 80 energies each) is otherwise a silent stretch of minutes in the log
            ctx.iteration("descent", it, history[-1])
            continue
        # positive-definite shift
        while True:
            t0 = time.perf_counter()
            fac = solver.factorize(K + mu * M if mu > 0 else K)
            tim["factor"] += time.perf_counter() - t0
            npos, nneg = fac.inertia
            if mu == 0.0:
                inertia = fac.inertia
            if nneg <= offset:
                break
            mu = max(4.0 * mu, 1e-6 * kscale)
        if rn <= tol and mu == 0.0:
            return NewtonResult(x, True, it - 1, rn, history, solver.backend,
                                _finish(tim, t_start), inertia)
        if mu == 0.0 and _stagnated(history, e, tol, window=stall_window):
            # K positive definite, the residual has not fallen for ``stall_window`` steps
            # and the energy no longer changes: the floating-point floor of this problem
            # lies above ``tol`` (seen: a wrinkle pattern sliding along its near-zero
            # rotation mode); accept, and say so in the history
            history.append({"iteration": it, "residual": rn, "energy": e,
                            "mode": "stagnated (round-off floor above tol)"})
            return NewtonResult(x, True, it - 1, rn, history, solver.backend,
                                _finish(tim, t_start), inertia)
        t0 = time.perf_counter()
        dx = -fac.solve(r)
        tim["solve"] += time.perf_counter() - t0
        slope = float(r @ dx)
        t0 = time.perf_counter()
        alpha, ok, rK = 1.0, False, None
        e_noise = 1e-10 * max(abs(e), 1e-300)   # energy differences below this are round-off
        while alpha >= 2.0 ** -20:
            xt = x + alpha * dx
            et = problem.energy(xt)
            if np.isfinite(et) and et <= e + c1 * alpha * slope:
                ok = True
                break
            if np.isfinite(et) and abs(et - e) <= e_noise and abs(alpha * slope) <= e_noise:
                # the energy cannot resolve the step (close to a minimum, or along a very
                # flat wrinkling direction): judge it by the residual instead
                rK = problem.residual_and_tangent(xt)
                if _norm(rK[0]) <= (1.0 - 1e-4 * alpha) * rn:
                    ok = True
                    break
                rK = None
            alpha *= 0.5
        tim["line_search"] += time.perf_counter() - t0
        if not ok:
            mu = max(4.0 * mu, 1e-6 * kscale)
            history.append({"iteration": it, "residual": rn, "energy": e, "shift": mu,
                            "alpha": 0.0, "mode": "rejected"})
            continue
        x, e = xt, et
        t0 = time.perf_counter()
        r, K = rK if rK is not None else problem.residual_and_tangent(x)
        tim["assembly"] += time.perf_counter() - t0
        rn = _norm(r)
        rec = {"iteration": it, "residual": rn, "energy": e, "shift": mu, "alpha": alpha,
               "step": alpha * _norm(dx), "mode": "shifted" if mu > 0 else "newton"}
        history.append(rec)
        if callback:
            callback(it, rec)
        if alpha == 1.0:
            mu = mu / 4.0 if mu > mu_min else 0.0
        if on_state:
            on_state(x, history, mu)
        ctx.iteration("descent", it, rec)
    raise ConvergenceError(f"minimize_energy: no stable equilibrium after {max_iter} steps "
                           f"(|R| = {rn:.3e}, tol {tol:.3e}, shift {mu:.2e})",
                           iterations=max_iter, residual=rn, history=history, x=x)


def _stagnated(history: list[dict], e: float, tol: float, *, window: int) -> bool:
    """No progress for ``window`` steps: the best residual of the last ``window`` steps is
    no better than half the best before them, all are within 100·tol, and the energy
    changed by less than 1e-8 relative over the window (far below any energy difference
    a study compares: wrinkling gains are 1e-4..1e-2 of E)."""
    res = [h["residual"] for h in history if "residual" in h]
    ens = [h["energy"] for h in history if "energy" in h]
    if len(res) < 2 * window:
        return False
    recent, before = res[-window:], res[:-window]
    return (min(recent) >= 0.5 * min(before) and max(recent) <= 100.0 * tol
            and abs(ens[-1] - ens[-window]) <= 1e-8 * max(abs(e), 1e-300))


def _escape_saddle(problem, x, e, K, M, ctx: SolverContext):
    """Step along the lowest-curvature eigenvector (K v = lambda M v, lambda < 0) with the
    largest energy decrease found by doubling the amplitude; returns (x, e, moved)."""
    n = K.shape[0]
    # shift just below the lowest eigenvalue (bracketed by PARDISO's inertia): far shifts
    # make shift-invert crawl when the negative eigenvalue is tiny (a pattern-rotation mode)
    offset = int(getattr(problem, "inertia_offset", 0))
    try:
        vals, vecs = lowest_eigenpairs(K, M, 1, ctx, offset=offset)
    except NumericalError:
        return x, e, False
    except spla.ArpackError:   # pragma: no cover
        return x, e, False
    v = vecs[:, 0]
    if vals[0] >= 0 or n == 0:
        return x, e, False
    v = v / max(np.abs(v).max(), 1e-300)
    amp = 1e-6 * max(1.0, float(np.abs(x).max()))
    best = (e, None)
    for _ in range(40):
        for sgn in (1.0, -1.0):
            et = problem.energy(x + sgn * amp * v)
            if np.isfinite(et) and et < best[0]:
                best = (et, sgn * amp)
        if best[1] is not None and abs(best[1]) < amp:
            break
        amp *= 2.0
    if best[1] is None:
        return x, e, False
    return x + best[1] * v, best[0], True


def descend(problem, x0: np.ndarray, ctx: SolverContext | None = None, *,
            max_iter: int = 300, callback: Callable[[int, dict], None] | None = None
            ) -> NewtonResult:
    """Energy descent to a stable equilibrium, with a tolerance above round-off.

    ``minimize_energy``'s default absolute floor (1e-13) can lie below the round-off of
    the residual in nondimensional units (measured floor ~5e-9 relative on the quickstart
    sector); use 1e-7 relative to the external force, 1e-9 of the force scale absolute.
    """
    fs = float(problem.force_scale()) if hasattr(problem, "force_scale") else 1.0
    return minimize_energy(problem, x0, ctx, max_iter=max_iter, rtol=DESCENT_RTOL,
                           atol=DESCENT_ATOL * fs, callback=callback)


def descend_after_newton(problem, x0: np.ndarray, failed: ConvergenceError,
                         ctx: SolverContext | None = None, *, max_iter: int = 300
                         ) -> NewtonResult:
    """:func:`descend` from ``x0`` after Newton from ``x0`` failed with ``failed``,
    without taking Newton's steps again.

    Where the tangent is positive definite, the descent's step is Newton's step
    −K⁻¹R (no shift) with the same energy Armijo backtracking from α = 1 (same c1). So
    while every Newton iteration factorised a positive-definite tangent (its inertia,
    beyond ``problem.inertia_offset``) and was accepted by the energy's Armijo test
    itself (record ``armijo``), and no state before the last met the descent's own
    tolerance, the descent from ``x0`` would take exactly Newton's iterates: it
    continues from Newton's last one (``failed.details["x"]``), with Newton's records
    as its first ones (tolerance, stagnation window, iteration count). Otherwise it
    descends from ``x0``, as :func:`descend`. Seen on a wrinkled path (two drops,
    1.2e5 DOFs): the first 14 descent iterations, ~50 s, repeated Newton's 15.
    """
    fs = float(problem.force_scale()) if hasattr(problem, "force_scale") else 1.0
    start = newton_prefix(problem, failed, DESCENT_RTOL, DESCENT_ATOL * fs)
    if start is None:
        return minimize_energy(problem, x0, ctx, max_iter=max_iter, rtol=DESCENT_RTOL,
                               atol=DESCENT_ATOL * fs)
    x_last, history0 = start
    if ctx is not None:
        ctx.log(f"energy descent from Newton's iterate {len(history0) - 1} (its steps were "
                "the descent's own: positive-definite tangent, energy Armijo steps)")
    return minimize_energy(problem, x_last, ctx, max_iter=max_iter, rtol=DESCENT_RTOL,
                           atol=DESCENT_ATOL * fs, history0=history0)


def newton_prefix(problem, failed: ConvergenceError, rtol: float, atol: float, *,
                  c1: float = 1e-4) -> tuple[np.ndarray, list[dict]] | None:
    """(Newton's last iterate, its records) if :func:`minimize_energy` with (``rtol``,
    ``atol``, ``c1``) from Newton's start would have taken the same steps (see
    :func:`descend_after_newton`), else None."""
    d = getattr(failed, "details", {}) or {}
    x, hist = d.get("x"), d.get("history") or []
    if x is None or len(hist) < 2 or d.get("c1", c1) != c1:
        return None
    offset = int(getattr(problem, "inertia_offset", 0))
    fs = float(np.linalg.norm(problem.external_force())) \
        if hasattr(problem, "external_force") else 0.0
    tol = atol + rtol * max(float(hist[0]["residual"]), fs)
    for h in hist[1:]:
        inertia = h.get("inertia")
        if not (h.get("armijo") and inertia is not None and inertia[1] <= offset
                and "energy" in h):
            return None
    if any(h["residual"] <= tol for h in hist[:-1]):
        return None       # the descent would have stopped (or left a saddle) before
    if len(hist) >= 2 * STALL_WINDOW:
        return None       # its stagnation test could have stopped it before
    return np.asarray(x), [dict(h) for h in hist]
