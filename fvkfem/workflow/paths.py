"""Solve paths of a 2D FvK problem: equilibrium, stability, branch switching, continuation.

* :func:`equilibrium` — Newton (energy line search), falling back to load stepping.
* :func:`stability` — lowest eigenpairs of K φ = λ M φ (M the L² mass) by shift-invert
  Lanczos with the shift bracketed below the spectrum by PARDISO's inertia (Sylvester);
  each mode labelled with its azimuthal wavenumber about the drop centre.
* :func:`branch_switch` — from an unstable axisymmetric state along the critical mode.
  An m ≠ 0 mode of an axisymmetric state is double (cos mθ, sin mθ); by the rotational
  symmetry every direction of that two-dimensional kernel gives the same wrinkled state up
  to a rotation, so one eigenvector suffices. :func:`kernel_check` verifies it by
  switching along the second eigenvector too and comparing energies.
* :func:`bendability_path` — march ε⁻¹ over decades in log steps (adaptive), from the
  axisymmetric branch through the detected onset onto the wrinkled branch, with the
  wrinkle number tracked and every change of m reported; each converged step goes to a
  callback (checkpointing, progress).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fvkfem.analysis.wrinkles import analyse_wrinkles, azimuthal_spectrum
from fvkfem.errors import ConvergenceError, NumericalError
from fvkfem.numerics.linear import LinearSolver
from fvkfem.numerics.newton import minimize_energy, newton, solve_with_load_stepping


# ----------------------------------------------------------------------- equilibrium
def equilibrium(problem, x0: np.ndarray, *, log: Callable[[str], None] = print,
                max_iter: int = 30):
    """Newton with the exact tangent; on failure, load stepping on ``load_factor``."""
    try:
        return newton(problem, x0, max_iter=max_iter)
    except ConvergenceError as exc:
        log(f"Newton from the initial state failed ({exc}); load stepping")
        res = solve_with_load_stepping(problem, x0, param="load_factor", target=1.0)
        return getattr(res, "result", res)


# ----------------------------------------------------------------------- stability
@dataclass
class Mode2D:
    value: float
    vector: np.ndarray
    m: int
    purity: float


@dataclass
class Stability2D:
    modes: list[Mode2D]
    n_negative: int
    shift: float
    wall_time_s: float

    @property
    def stable(self) -> bool:
        return self.n_negative == 0

    @property
    def lambda_min(self) -> float:
        return self.modes[0].value if self.modes else float("nan")

    def multiplets(self, rtol: float = 2e-2) -> list[list[Mode2D]]:
        """Modes grouped by equal m and eigenvalues within rtol (discrete symmetry is
        only approximate on an unstructured mesh)."""
        groups: list[list[Mode2D]] = []
        for md in self.modes:
            for g in groups:
                if g[0].m == md.m and abs(md.value - g[0].value) <= rtol * max(abs(g[0].value), 1e-300):
                    g.append(md)
                    break
            else:
                groups.append([md])
        return groups

    def to_dict(self) -> dict:
        return {"stable": self.stable, "n_negative": self.n_negative,
                "lambda_min": self.lambda_min,
                "modes": [{"lambda": md.value, "m": md.m, "purity": md.purity}
                          for md in self.modes]}


def mode_wavenumber(problem, v: np.ndarray, center: Sequence[float], radii: Sequence[float],
                    n_theta: int = 512) -> tuple[int, float]:
    """Dominant azimuthal wavenumber of the w-part of a DOF vector and its power share."""
    from fvkfem.workflow.analyse import sampler

    fv, f0 = sampler(problem, v), sampler(problem, 0 * v)
    spec = azimuthal_spectrum(lambda p: fv(p) - f0(p), center, np.asarray(radii), n_theta)
    power = (spec.amplitudes**2).sum(axis=0)
    m = int(np.argmax(power))
    return m, float(power[m] / max(power.sum(), 1e-300))


def stability(problem, x: np.ndarray, *, k: int = 6, center=(0.0, 0.0),
              radii: Sequence[float] = (0.9, 1.1, 1.5), tol: float = 1e-8) -> Stability2D:
    """Lowest ``k`` (at least all negative + 2) eigenpairs of the tangent at x."""
    t0 = time.perf_counter()
    K = problem.tangent(x).tocsr()
    M = problem.mass_matrix().tocsr()
    offset = int(getattr(problem, "inertia_offset", 0))
    solver = LinearSolver("auto")
    fac = solver.factorize(K)
    scale = float(np.mean(np.abs(K.diagonal())) / np.mean(M.diagonal()))
    if fac.inertia is None:  # no inertia available: a small negative shift
        n_neg, sigma = -1, -1e-8 * scale
    else:
        n_neg = fac.inertia[1] - offset
        sigma = -1e-9 * scale
        tries = 0
        while (solver.factorize(K - sigma * M).inertia[1] - offset) > 0:
            sigma *= 4.0
            tries += 1
            if tries > 60:
                raise NumericalError("could not bracket the lowest eigenvalue of the tangent")
    op_solver = LinearSolver("auto")
    op = op_solver.factorize((K - sigma * M).tocsr())
    OPinv = spla.LinearOperator(K.shape, matvec=op.solve, dtype=float)
    kk = max(k, (n_neg if n_neg > 0 else 0) + 2)
    try:
        vals, vecs = spla.eigsh(K, k=min(kk, K.shape[0] - 2), M=M, sigma=sigma, which="LM",
                                OPinv=OPinv, tol=tol)
    except spla.ArpackNoConvergence as exc:
        raise ConvergenceError("eigsh (shift-invert) did not converge on the 2D tangent",
                               iterations=None) from exc
    order = np.argsort(vals)
    modes = []
    for i in order:
        m, pur = mode_wavenumber(problem, vecs[:, i], center, radii)
        modes.append(Mode2D(float(vals[i]), vecs[:, i], m, pur))
    if n_neg < 0:
        n_neg = int(np.sum(vals < 0))
    return Stability2D(modes, int(n_neg), float(sigma), time.perf_counter() - t0)


# ----------------------------------------------------------------------- energy descent
def descend(problem, x0: np.ndarray, *, max_iter: int = 300, callback=None):
    """Energy descent to a stable equilibrium, with a tolerance above round-off.

    ``minimize_energy``'s default absolute floor (1e-13) can lie below the round-off of
    the residual in nondimensional units (measured floor ~5e-9 relative on the quickstart
    sector); use 1e-7 relative to the external force, 1e-9 of the force scale absolute.
    """
    fs = float(problem.force_scale()) if hasattr(problem, "force_scale") else 1.0
    return minimize_energy(problem, x0, max_iter=max_iter, rtol=1e-7, atol=1e-9 * fs,
                           callback=callback)


# ----------------------------------------------------------------------- branch switch
def _w_max(problem, v: np.ndarray) -> float:
    _, w = problem.split(v)
    return float(np.max(np.abs(w))) or 1.0


def branch_switch(problem, x_axi: np.ndarray, mode: Mode2D, *, amplitude: float,
                  log: Callable[[str], None] = print, max_iter: int = 200):
    """Perturb the unstable state along ``mode`` and descend the energy to a minimum.

    Returns (x, result, info): the new state must be a converged, stable equilibrium with
    lower energy than the axisymmetric one (checked; a violation raises).
    """
    e0 = problem.energy(x_axi)
    v = mode.vector / _w_max(problem, mode.vector)
    # 1D search along the mode first: the energy falls like λ s²/2 and turns up at the
    # amplitude the nonlinearity allows; start the descent from the best sampled point
    trial = amplitude * 2.0 ** np.arange(-2, 6)
    energies = [problem.energy(x_axi + a * v) for a in trial]
    a_best = float(trial[int(np.argmin(energies))])
    log(f"branch switch: best amplitude along the mode {a_best:.3e} "
        f"(energy {min(energies) - e0:+.3e} relative to the axisymmetric state)")
    x1 = x_axi + a_best * v
    def progress(it: int, h: dict) -> None:
        if it % 10 == 0:
            log(f"  energy descent: iteration {it}, |R| = {h.get('residual', float('nan')):.3e}, "
                f"E = {h.get('energy', float('nan')):.10e}")

    res = descend(problem, x1, max_iter=max_iter, callback=progress)
    e1 = problem.energy(res.x)
    info = {"energy_axisymmetric": e0, "energy_wrinkled": e1, "mode_m": mode.m,
            "mode_lambda": mode.value, "amplitude": a_best,
            "iterations": res.iterations, "inertia": res.inertia}
    if not e1 < e0:
        raise NumericalError("branch switch did not lower the energy "
                             f"({e1:.6e} >= {e0:.6e})", **info)
    log(f"branch switch along m = {mode.m}: energy {e0:.6e} -> {e1:.6e} "
        f"in {res.iterations} iterations")
    return res.x, res, info


def kernel_check(problem, x_axi: np.ndarray, pair: Sequence[Mode2D], amplitude: float,
                 log: Callable[[str], None] = print) -> dict:
    """Switch along both eigenvectors of a double mode; report the energy difference."""
    energies = []
    for md in pair[:2]:
        x, _, info = branch_switch(problem, x_axi, md, amplitude=amplitude, log=log)
        energies.append(info["energy_wrinkled"])
    rel = abs(energies[0] - energies[1]) / max(abs(energies[0]), 1e-300)
    return {"energies": energies, "relative_difference": rel}


# ----------------------------------------------------------------------- continuation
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


def wrinkle_state(problem, x, center, r_lo: float, r_hi: float, *, n_r: int = 40,
                  n_theta: int = 512, exclude=()):
    """Wrinkle measurement on circles r_lo..r_hi about ``center`` (None if flat)."""
    from fvkfem.workflow.analyse import sampler

    radii = np.linspace(r_lo, r_hi, n_r)
    spec = azimuthal_spectrum(sampler(problem, x), center, radii, n_theta)
    scale = max(float(np.max(np.abs(spec.mean))), 1e-300)
    return analyse_wrinkles(spec, exclude=exclude, min_amplitude=1e-6 * scale), spec


def bendability_path(problem, x0: np.ndarray, eps_start: float, eps_end: float,
                     D_of_eps: Callable[[float], float], *, center=(0.0, 0.0),
                     radii: tuple[float, float] = (0.6, 2.0), monitor_stability: bool = True,
                     first_step: float = 0.25, max_step: float = 0.5, min_step: float = 0.01,
                     log: Callable[[str], None] = print,
                     on_step: Callable[[PathStep, np.ndarray], None] | None = None,
                     start_branch: str = "axisymmetric", switch_amplitude: float | None = None
                     ) -> tuple[np.ndarray, list[PathStep], list[dict]]:
    """March log10 ε⁻¹ from eps_start to eps_end; returns (x, steps, events).

    Axisymmetric branch: Newton; the inertia of each converged tangent is checked; at the
    first negative eigenvalue the lowest modes are computed and the branch is switched
    along the critical one. Wrinkled branch: Newton from the secant predictor, accepted if
    the tangent is positive definite, else energy minimisation. Events: onset (with the
    critical m and eigenvalues) and every change of the wrinkle number (with both m and
    the energies before/after).
    """
    s, s_end = math.log10(eps_start), math.log10(eps_end)
    h = first_step * (1 if s_end >= s else -1)
    x = np.array(x0, float)
    branch = start_branch
    steps: list[PathStep] = []
    events: list[dict] = []
    x_prev, s_prev = None, None

    def measure(xc):
        wr, _ = wrinkle_state(problem, xc, center, *radii)
        return (wr.number, wr.amplitude) if wr is not None else (None, None)

    def solve_at(si: float, xg: np.ndarray):
        problem.set_param("D", D_of_eps(10.0**si))
        t0 = time.perf_counter()
        if branch == "axisymmetric":
            try:
                res = newton(problem, xg)
                method = "newton"
            except ConvergenceError as exc:
                # near an instability the primary branch's Newton stalls: descend the
                # energy instead; it stops only at a stable state (reported as an event)
                log(f"Newton failed on the primary branch ({exc}); energy descent")
                res = descend(problem, xg)
                method = "energy-descent"
        else:
            try:
                res = newton(problem, xg, max_iter=15)
                method = "newton"
                if res.inertia is not None and res.inertia[1] > int(getattr(problem, "inertia_offset", 0)):
                    raise ConvergenceError("Newton reached an unstable state")
            except ConvergenceError:
                res = descend(problem, xg)
                method = "energy-descent"
        return res, method, time.perf_counter() - t0

    # first point
    res, method, dt = solve_at(s, x)
    x = res.x
    while True:
        if branch == "axisymmetric" and method == "energy-descent":
            m0, _ = measure(x)
            events.append({"event": "primary branch lost", "eps_inv": 10.0**s,
                           "wrinkle_number": m0,
                           "note": "Newton failed on the primary branch; the energy descent "
                                   "reached a stable state, followed from here on"})
            branch = "wrinkled"
        stable = None
        if res.inertia is not None:
            stable = res.inertia[1] <= int(getattr(problem, "inertia_offset", 0))
        if branch == "axisymmetric" and monitor_stability and stable is False:
            st = stability(problem, x, center=center, radii=np.linspace(*radii, 5))
            crit = st.modes[0]
            ev = {"event": "onset", "eps_inv": 10.0**s, "critical_m": crit.m,
                  "eigenvalues": [(md.m, md.value) for md in st.modes[:6]],
                  "n_negative": st.n_negative,
                  "double": [len(g) for g in st.multiplets()][:4]}
            log(f"onset of wrinkling at eps^-1 = {10.0**s:.4g}: {st.n_negative} negative "
                f"eigenvalue(s), critical m = {crit.m} (lambda = {crit.value:.3e})")
            amp = switch_amplitude if switch_amplitude is not None else 0.02 * _w_max(problem, x)
            x, r2, info = branch_switch(problem, x, crit, amplitude=amp, log=log)
            ev.update(info)
            events.append(ev)
            branch, method, stable = "wrinkled", "branch-switch", True
            res = r2
            x_prev = None
        m, amp = measure(x)
        if branch == "wrinkled" and steps and steps[-1].branch == "wrinkled" and \
                m != steps[-1].wrinkle_number:
            events.append({"event": "wrinkle number change", "eps_inv": 10.0**s,
                           "from": steps[-1].wrinkle_number, "to": m,
                           "energy_before": steps[-1].energy, "energy_after": problem.energy(x)})
            log(f"wrinkle number changed {steps[-1].wrinkle_number} -> {m} at eps^-1 = {10.0**s:.4g}")
        step = PathStep(10.0**s, problem.D, problem.energy(x), res.iterations, method, branch,
                        m if branch == "wrinkled" else None, amp if branch == "wrinkled" else None,
                        stable, dt)
        steps.append(step)
        log(f"eps^-1 = {10.0**s:9.4g}  {branch:12s} {method:15s} it = {res.iterations:3d}  "
            f"m = {step.wrinkle_number}  E = {step.energy:.8e}")
        if on_step:
            on_step(step, x)
        if (s_end - s) * np.sign(h) <= 1e-12:
            break
        h = np.sign(h) * min(abs(h), abs(s_end - s))
        while True:
            s_try = s + h
            xg = x if x_prev is None else x + (x - x_prev) * (h / (s - s_prev))
            try:
                res, method, dt = solve_at(s_try, xg)
                break
            except ConvergenceError as exc:
                h *= 0.5
                log(f"step to eps^-1 = {10.0**s_try:.4g} failed ({exc}); halving to {abs(h):.3g} decades")
                if abs(h) < min_step:
                    problem.set_param("D", D_of_eps(10.0**s))
                    raise ConvergenceError(f"bendability continuation stalled at eps^-1 = "
                                           f"{10.0**s:.4g} (step below {min_step} decades)",
                                           iterations=getattr(exc, "iterations", None),
                                           residual=getattr(exc, "residual", None))
        x_prev, s_prev = x, s
        x, s = res.x, s_try
        if res.iterations <= 4:
            h = np.sign(h) * min(abs(h) * 1.5, max_step)
        elif res.iterations > 8:
            h *= 0.7
    return x, steps, events
