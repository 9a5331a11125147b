"""Newton's method with the exact tangent, backtracking line search and load stepping.

Works on any object with the problem protocol (``fvkfem.fem.problem.FvKProblem``):
``residual(x)``, ``tangent(x)`` (or ``residual_and_tangent(x)``), ``energy(x)`` (for the
energy line search), ``get_param``/``set_param`` (for load stepping). Numerics knows the
protocol, not the physics.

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
  'energy': Armijo on the energy, Pi(x + alpha dx) <= Pi(x) + c1 alpha R.dx; used only
      when dx is a descent direction (R.dx < 0, i.e. positive curvature along dx); else the
      step falls back to the residual test (recorded in the history).
  None: full steps.
Convergence: ||R|| <= atol + rtol * max(||R(x0)||, ||F_ext||) (2-norms), or a tiny step
(||dx|| <= stol (1 + ||x||)) together with ||R|| <= 1e3 * (that tolerance).
Failure raises ``fvkfem.errors.ConvergenceError`` (iterations, residual, history); a
non-finite residual is never returned.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from fvkfem.errors import ConvergenceError, NumericalError

from .linear import LinearSolver, lowest_eigenpairs, stiffness_scale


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


def newton(problem, x0: np.ndarray, *, rtol: float = 1e-10, atol: float = 1e-13,
           stol: float = 1e-14, max_iter: int = 30, line_search: str | None = "energy",
           c1: float = 1e-4, min_alpha: float = 2.0 ** -12,
           linear_solver: LinearSolver | None = None,
           callback: Callable[[int, dict], None] | None = None,
           force_scale: float | None = None) -> NewtonResult:
    """Solve residual(x) = 0 from x0. Raises ConvergenceError on failure."""
    t_start = time.perf_counter()
    solver = linear_solver if linear_solver is not None else LinearSolver("auto")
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
                    ok = np.isfinite(et) and et <= e + c1 * alpha * slope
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
        rec = {"iteration": it, "residual": rn, "alpha": alpha, "step": step, "mode": mode}
        if use_energy:
            rec["energy"] = e
        history.append(rec)
        if callback:
            callback(it, rec)
        if rn <= tol or (step <= stol * (1.0 + _norm(x)) and rn <= 1e3 * tol) or \
                _newton_floor(history, tol):
            return NewtonResult(x, True, it, rn, history, solver.backend,
                                _finish(tim, t_start), inertia)
        t0 = time.perf_counter()
        K = problem.tangent(x)
        tim["assembly"] += time.perf_counter() - t0

    raise ConvergenceError(f"Newton did not converge in {max_iter} iterations "
                           f"(|R| = {rn:.3e}, tol {tol:.3e})", iterations=max_iter, residual=rn,
                           history=history)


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


@dataclass
class LoadSteppingResult:
    x: np.ndarray
    steps: list[dict]           # accepted steps: param value, newton iterations
    newton: list[NewtonResult]
    rejected: int

    @property
    def iterations(self) -> int:
        return sum(r.iterations for r in self.newton)


def solve_with_load_stepping(problem, x0: np.ndarray, *, param: str = "load_factor",
                             target: float = 1.0, start: float | None = None,
                             first_step: float | None = None, min_step: float = 1e-6,
                             grow: float = 2.0, max_steps: int = 200, predictor: bool = True,
                             callback: Callable[[dict], None] | None = None,
                             **newton_kw) -> LoadSteppingResult:
    """Ramp ``param`` from ``start`` (default: current value) to ``target``.

    Tries the full increment first; when Newton fails the increment is halved (down to
    ``min_step`` times |target - start|), after a success it grows by ``grow``. With
    ``predictor`` the start of each Newton solve is the secant extrapolation of the last two
    accepted states (falls back to the last state when that Newton fails). The
    problem's parameter is left at the last accepted value (= target on success).
    """
    p0 = problem.get_param(param) if start is None else float(start)
    span = target - p0
    x = np.array(x0, dtype=float, copy=True)
    if span == 0:
        problem.set_param(param, target)
        res = newton(problem, x, **newton_kw)
        return LoadSteppingResult(res.x, [{param: target, "iterations": res.iterations}], [res], 0)
    dp = span if first_step is None else np.sign(span) * abs(first_step)
    p = p0
    x_prev, p_prev = None, None
    steps, results, rejected = [], [], 0
    solver = newton_kw.pop("linear_solver", None) or LinearSolver("auto")
    for _ in range(max_steps):
        trial = p + dp
        if (trial - target) * np.sign(span) > 0:
            trial = target
        problem.set_param(param, trial)
        starts = [x]
        if predictor and x_prev is not None and p != p_prev:
            starts.insert(0, x + (trial - p) / (p - p_prev) * (x - x_prev))
        res, exc = None, None
        for xs in starts:
            try:
                res = newton(problem, xs, linear_solver=solver, **newton_kw)
                break
            except ConvergenceError as e:
                exc = e
        if res is None:
            rejected += 1
            dp *= 0.5
            if abs(dp) < min_step * abs(span):
                problem.set_param(param, p)
                raise ConvergenceError(f"load stepping in {param!r} stalled at {p:.6g} "
                                       f"(target {target:.6g}): {exc}",
                                       iterations=exc.iterations, residual=exc.residual,
                                       param=param, reached=p, steps=steps) from exc
            continue
        x_prev, p_prev = x, p
        x, p = res.x, trial
        results.append(res)
        info = {param: p, "iterations": res.iterations, "residual": res.residual_norm}
        steps.append(info)
        if callback:
            callback(info)
        if p == target:
            return LoadSteppingResult(x, steps, results, rejected)
        dp *= grow
    problem.set_param(param, p)
    raise ConvergenceError(f"load stepping in {param!r}: {max_steps} steps did not reach "
                           f"{target}", param=param, reached=p, steps=steps)


def minimize_energy(problem, x0: np.ndarray, *, rtol: float = 1e-10, atol: float = 1e-13,
                    max_iter: int = 200, metric=None, shift0: float | None = None,
                    c1: float = 1e-4, linear_solver: LinearSolver | None = None,
                    callback: Callable[[int, dict], None] | None = None,
                    stall_window: int = 25) -> NewtonResult:
    """Shifted (Levenberg-Marquardt) Newton that descends the energy to a local *minimum*.

    Each step factorises K + mu M (M: ``metric``, default ``problem.mass_matrix()``) with
    PARDISO's LDL^T and raises mu until the inertia shows no negative pivot (beyond
    ``problem.inertia_offset``), so the step -(K + mu M)^-1 R is a descent direction even
    where K is indefinite (near the wrinkling onset, or from an unstable axisymmetric
    state); directions of negative curvature are amplified, so saddles are escaped.
    Energy Armijo backtracking; mu shrinks by 4 after a full step and grows by 4 after a
    failed line search. Converged when ||R|| <= atol + rtol max(||R0||, ||F||) *and* K
    itself is positive definite (a stable equilibrium); ``result.inertia`` reports it.
    Needs the PARDISO backend (inertia) and a non-saddle problem (Morley).
    Raises ConvergenceError after ``max_iter`` steps.
    """
    if getattr(problem, "saddle_point", False):
        raise NotImplementedError("minimize_energy needs an energy (not a mixed Lagrangian)")
    t_start = time.perf_counter()
    solver = linear_solver if linear_solver is not None else LinearSolver("pardiso")
    if solver.backend != "pardiso":
        raise NumericalError("minimize_energy needs the inertia of PARDISO (pypardiso)")
    M = problem.mass_matrix() if metric is None else metric
    offset = int(getattr(problem, "inertia_offset", 0))
    x = np.array(x0, dtype=float, copy=True)
    r, K = problem.residual_and_tangent(x)
    e = problem.energy(x)
    rn = _norm(r)
    fs = _norm(problem.external_force()) if hasattr(problem, "external_force") else 0.0
    tol = atol + rtol * max(rn, fs)
    kscale = stiffness_scale(K, M)
    mu_min = 1e-12 * kscale
    mu = 0.0 if shift0 is None else shift0
    history = [{"iteration": 0, "residual": rn, "energy": e, "shift": mu}]
    tim = {"assembly": 0.0, "factor": 0.0, "solve": 0.0, "line_search": 0.0}
    inertia = None
    for it in range(1, max_iter + 1):
        if rn <= tol:
            # stationary: a minimum if K itself is positive definite, else a saddle
            t0 = time.perf_counter()
            fac0 = solver.factorize(K)
            tim["factor"] += time.perf_counter() - t0
            inertia = fac0.inertia
            if inertia[1] <= offset:
                return NewtonResult(x, True, it - 1, rn, history, solver.backend,
                                    _finish(tim, t_start), inertia)
            nz = zero_modes(K, M, inertia[1] - offset, kscale, offset=offset)
            if nz:
                # e.g. the rotation of a wrinkle pattern (a Goldstone mode of the broken
                # rotational symmetry): an exact zero eigenvalue whose pivot may come out
                # negative by round-off; the state is marginally, not truly, unstable
                return NewtonResult(x, True, it - 1, rn, history, solver.backend,
                                    _finish(tim, t_start), inertia, zero_modes=nz)
            x, e, moved = _escape_saddle(problem, x, e, K, M)
            if not moved:
                raise ConvergenceError("minimize_energy: stuck at a saddle point",
                                       iterations=it, residual=rn, history=history,
                                       inertia=inertia)
            r, K = problem.residual_and_tangent(x)
            rn = _norm(r)
            mu = max(mu, 1e-6 * kscale)
            history.append({"iteration": it, "residual": rn, "energy": e, "shift": mu,
                            "mode": "negative-curvature"})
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
    raise ConvergenceError(f"minimize_energy: no stable equilibrium after {max_iter} steps "
                           f"(|R| = {rn:.3e}, tol {tol:.3e}, shift {mu:.2e})",
                           iterations=max_iter, residual=rn, history=history)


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


def zero_modes(K, M, n_neg: int, kscale: float, gap: float = 1e-3, offset: int = 0) -> int:
    """n_neg if the n_neg lowest eigenvalues of K v = λ M v are numerically zero, i.e.
    |λ_i| <= gap · λ_+ with λ_+ the next (positive) eigenvalue (symmetry modes), else 0."""
    if n_neg <= 0 or n_neg > 4:
        return 0
    # shift-invert just below the spectrum (PARDISO): SuperLU at a fixed far shift crawls
    # on 1e5 DOFs with near-zero eigenvalues
    try:
        vals = lowest_eigenpairs(K, M, n_neg + 1, offset=offset, scale=kscale, vectors=False)
    except Exception:   # pragma: no cover - eigsh failure: do not claim zero modes
        return 0
    vals = np.sort(vals)
    lam_plus = vals[n_neg]
    if lam_plus <= 0:
        return 0
    return n_neg if np.all(np.abs(vals[:n_neg]) <= gap * lam_plus) else 0


def _escape_saddle(problem, x, e, K, M):
    """Step along the lowest-curvature eigenvector (K v = lambda M v, lambda < 0) with the
    largest energy decrease found by doubling the amplitude; returns (x, e, moved)."""
    import scipy.sparse.linalg as spla
    n = K.shape[0]
    # shift just below the lowest eigenvalue (bracketed by PARDISO's inertia): far shifts
    # make shift-invert crawl when the negative eigenvalue is tiny (a pattern-rotation mode)
    offset = int(getattr(problem, "inertia_offset", 0))
    try:
        vals, vecs = lowest_eigenpairs(K, M, 1, offset=offset)
    except NumericalError:
        return x, e, False
    except (spla.ArpackNoConvergence, spla.ArpackError):   # pragma: no cover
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
