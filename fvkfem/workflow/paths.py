"""Solve paths of a 2D FvK problem: equilibrium, stability, branch switching, continuation.

* :func:`equilibrium` — Newton (energy line search), falling back to load stepping.
* :func:`stability` — lowest eigenpairs of K φ = λ M φ (M the L² mass) by shift-invert
  Lanczos with the shift bracketed below the spectrum by PARDISO's inertia (Sylvester);
  each mode labelled with its azimuthal wavenumber about the drop centre.
* :func:`branch_switch` — from an unstable axisymmetric state along the critical mode.
  An m ≠ 0 mode of an axisymmetric state is double (cos mθ, sin mθ); by the rotational
  symmetry every direction of that two-dimensional kernel gives the same wrinkled state up
  to a rotation, so one eigenvector suffices. :func:`kernel_check` verifies it by
  switching along the second eigenvector too and comparing energies, azimuthal spectra
  and the states after the best rotation.
* :func:`bendability_path` — march ε⁻¹ over decades in log steps (adaptive), from the
  axisymmetric branch through the detected onset onto the wrinkled branch, with the
  wrinkle number tracked and every change of m reported; each converged step goes to a
  callback (checkpointing, progress).
* :func:`load_path` — continuation in a load (pressure, pre-tension) by pseudo-arclength,
  passing folds (reported), with the tangent's inertia at every point.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import scipy.sparse.linalg as spla

from fvkfem.analysis.wrinkles import analyse_wrinkles, azimuthal_spectrum
from fvkfem.errors import ConvergenceError, NumericalError
from fvkfem.numerics.linear import LinearSolver, shift_below_spectrum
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

    def switch_mode(self, preferred_m: int | None = None) -> Mode2D:
        """The mode to switch along: the lowest unstable mode labelled ``preferred_m``
        (the wavenumber of a cyclic sector, 360°/angle: the user asked for that pattern;
        its harmonics 2m, 3m, ... can be more unstable far past onset), else the lowest."""
        if preferred_m:
            for md in self.modes:
                if md.m == preferred_m and md.value < 0:
                    return md
        return self.modes[0]

    def to_dict(self) -> dict:
        return {"stable": self.stable, "n_negative": self.n_negative,
                "perturbed_pivots": getattr(self, "perturbed_pivots", 0),
                "lambda_min": self.lambda_min,
                "modes": [{"lambda": md.value, "m": md.m, "purity": md.purity}
                          for md in self.modes]}


def mode_wavenumber(problem, v: np.ndarray, center: Sequence[float], radii: Sequence[float],
                    n_theta: int = 512) -> tuple[int, float]:
    """Dominant azimuthal wavenumber of the w-part of a DOF vector and its power share."""
    from fvkfem.workflow.analyse import sampler

    fv, f0 = sampler(problem, v), sampler(problem, 0 * v)
    try:
        spec = azimuthal_spectrum(lambda p: fv(p) - f0(p), center, np.asarray(radii), n_theta)
    except ValueError:   # a labelling circle leaves the sheet: the mode stays unlabelled
        return -1, 0.0
    power = (spec.amplitudes**2).sum(axis=0)
    m = int(np.argmax(power))
    return m, float(power[m] / max(power.sum(), 1e-300))


def stability(problem, x: np.ndarray, *, k: int = 6, center=(0.0, 0.0),
              radii: Sequence[float] = (0.9, 1.1, 1.5), tol: float = 1e-8,
              max_modes: int = 16, preferred_m: int | None = None) -> Stability2D:
    """Lowest eigenpairs of the tangent at x: ``k``, or all negative ones + 2, at most
    ``max_modes`` (far past onset a sector has dozens of unstable harmonics and radial
    overtones; ``n_negative`` always counts them all, by Sylvester's inertia). With
    ``preferred_m`` (a sector's wavenumber) the count is doubled, up to all negative + 2,
    until a negative mode labelled ``preferred_m`` is among those computed."""
    t0 = time.perf_counter()
    K = problem.tangent(x).tocsr()
    M = problem.mass_matrix().tocsr()
    offset = int(getattr(problem, "inertia_offset", 0))
    solver = LinearSolver("auto")
    fac = solver.factorize(K)
    scale = float(np.mean(np.abs(K.diagonal())) / np.mean(M.diagonal()))
    perturbed = int(fac.info.get("perturbed_pivots", 0))
    if fac.inertia is None:  # no inertia available: a small negative shift
        n_neg, sigma = -1, -1e-8 * scale
        op = LinearSolver("auto").factorize((K - sigma * M).tocsr())
    else:   # the bracketing's last factorisation is the shift-invert operator
        n_neg = fac.inertia[1] - offset
        sigma, op = shift_below_spectrum(solver, K, M, start=-1e-9 * scale, offset=offset)
    OPinv = spla.LinearOperator(K.shape, matvec=op.solve, dtype=float)
    k_all = max(k, (n_neg if n_neg > 0 else 0) + 2)
    kk = min(k_all, max(k, max_modes))
    while True:
        try:
            # fixed start vector: ARPACK's random start would make the direction chosen
            # inside a double kernel (and so the branch switch) differ from run to run
            v0 = np.random.default_rng(12345).standard_normal(K.shape[0])
            vals, vecs = spla.eigsh(K, k=min(kk, K.shape[0] - 2), M=M, sigma=sigma, which="LM",
                                    OPinv=OPinv, tol=tol, v0=v0)
        except spla.ArpackNoConvergence as exc:
            raise ConvergenceError("eigsh (shift-invert) did not converge on the 2D tangent",
                                   iterations=None) from exc
        order = np.argsort(vals)
        modes = []
        for i in order:
            m, pur = mode_wavenumber(problem, vecs[:, i], center, radii)
            modes.append(Mode2D(float(vals[i]), vecs[:, i], m, pur))
        found = any(md.m == preferred_m and md.value < 0 for md in modes)
        if not preferred_m or found or kk >= k_all:
            break
        kk = min(2 * kk, k_all)
    if n_neg < 0:
        n_neg = int(np.sum(vals < 0))
    st = Stability2D(modes, int(n_neg), float(sigma), time.perf_counter() - t0)
    st.perturbed_pivots = perturbed   # > 0: singular/ill-conditioned tangent, inertia uncertain
    return st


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


def default_switch_amplitude(problem, x: np.ndarray, scene=None) -> float:
    """Starting amplitude of the 1D search along the critical mode (the search then spans
    ×1/4 .. ×32): 2 % of max|w| of the axisymmetric state; for a flat state (an annulus)
    0.1 (S/Y)^{1/2} L, the slack-strain scale of tension-field wrinkles
    (A k ~ (2|ε_θθ|)^{1/2}, ε_θθ ~ S/Y, wavelength ~ L/10)."""
    wmax = float(np.max(np.abs(problem.split(x)[1]))) if x.size else 0.0
    if wmax > 0:
        return 0.02 * wmax
    strain = (scene.stress_scale / scene.Y) if scene is not None and scene.Y else 1e-3
    return 0.1 * math.sqrt(strain)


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
                 log: Callable[[str], None] = print, *, center: Sequence[float] = (0.0, 0.0),
                 radii: Sequence[float] | None = None, n_theta: int = 512) -> dict:
    """Switch along both eigenvectors of a double mode and compare the two wrinkled states.

    An m ≠ 0 eigenvalue of an axisymmetric state is double, its eigenvectors spanning
    {cos mθ, sin mθ}·f(r); a rotation of the sheet maps that kernel onto itself, so a
    switch along any direction of it must reach the same wrinkled state up to a rotation
    (this is why :func:`branch_switch` needs one eigenvector only). Checked, for the two
    states x₁, x₂ reached from ``pair[0]`` and ``pair[1]`` (each a converged, stable
    equilibrium below the axisymmetric energy, as branch_switch guarantees):

    * ``relative_difference`` = |Π(x₁) − Π(x₂)| / |Π(x₁)| (equal energies);
    * with ``radii`` (circles about ``center``, in the wrinkled zone): the azimuthal
      amplitude spectra A_m(r) = 2|ŵ_m(r)| of w, invariant under a rotation:
      ``spectrum_difference`` = max_{r, m≥1} |A¹_m − A²_m| / max A¹; the rotation angle
      α from the phases of the dominant mode M (ŵ²_M = ŵ¹_M e^{−iMα}, averaged over the
      circles, determined modulo 2π/M) and ``rotation_residual`` =
      max |w₂(r, θ) − w₁(r, θ − α)| / max |w₁ − ŵ¹_0| on the circles (the non-axisymmetric
      part is compared).

    Returns a dict with those numbers, the energies, the modes' m and eigenvalues,
    ``m_dominant``, ``rotation_deg``, and ``states`` = (x₁, x₂).
    """
    if len(pair) < 2:
        raise NumericalError("kernel_check needs the two modes of a double eigenvalue")
    energies, states, inertia = [], [], []
    for md in pair[:2]:
        x, _, info = branch_switch(problem, x_axi, md, amplitude=amplitude, log=log)
        energies.append(info["energy_wrinkled"])
        states.append(x)
        inertia.append(info.get("inertia"))
    rel = abs(energies[0] - energies[1]) / max(abs(energies[0]), 1e-300)
    out = {"energies": energies, "relative_difference": rel,
           "modes": [(md.m, md.value) for md in pair[:2]], "inertia": inertia,
           "states": tuple(states)}
    if radii is None:
        return out
    from fvkfem.workflow.analyse import sampler

    radii = np.asarray(radii, float)
    th = 2.0 * np.pi * np.arange(n_theta) / n_theta
    c = np.asarray(center, float)

    def on_circles(x, shift=0.0):
        pts = np.hstack([np.vstack([c[0] + r * np.cos(th - shift), c[1] + r * np.sin(th - shift)])
                         for r in radii])
        return np.asarray(sampler(problem, x)(pts), float).reshape(len(radii), n_theta)

    w1, w2 = on_circles(states[0]), on_circles(states[1])
    f1, f2 = np.fft.rfft(w1, axis=1) / n_theta, np.fft.rfft(w2, axis=1) / n_theta
    A1, A2 = 2 * np.abs(f1[:, 1:]), 2 * np.abs(f2[:, 1:])
    spec_diff = float(np.max(np.abs(A1 - A2)) / max(float(np.max(A1)), 1e-300))
    M = int(np.argmax((A1 ** 2).sum(axis=0))) + 1
    z = np.sum(f2[:, M] * np.conj(f1[:, M]))          # ~ e^{-iMα} Σ|ŵ_M|²
    alpha = float(-np.angle(z) / M) % (2 * np.pi / M)
    w1_rot = on_circles(states[0], shift=alpha)
    nonaxi = w1 - w1.mean(axis=1, keepdims=True)
    resid = float(np.max(np.abs(w2 - w1_rot)) / max(float(np.max(np.abs(nonaxi))), 1e-300))
    out.update(m_dominant=M, spectrum_difference=spec_diff, rotation_deg=math.degrees(alpha),
               rotation_residual=resid)
    log(f"kernel check (m = {M}): energies differ by {rel:.2e} (relative), amplitude "
        f"spectra by {spec_diff:.2e}; x2 = x1 rotated by {math.degrees(alpha):.3f} deg "
        f"(residual {resid:.2e})")
    return out


# ----------------------------------------------------------------------- continuation
def _tangent_predictor(problem, x: np.ndarray, D_of_eps, s: float) -> np.ndarray:
    """dx/ds at a converged state, s = log10 ε⁻¹: K dx/dD = −∂R/∂D, dD/ds = D'(ε⁻¹) ε⁻¹ ln 10
    (finite difference of D_of_eps in s). Falls back to zero if the solve fails."""
    try:
        K = problem.tangent(x)
        dR = problem.d_residual_d_param(x, "D")
        dxdD = -LinearSolver("auto").factorize(K.tocsr()).solve(dR)
        ds = 1e-6
        dDds = (D_of_eps(10.0 ** (s + ds)) - D_of_eps(10.0 ** (s - ds))) / (2 * ds)
        t = dxdD * dDds
        return t if np.all(np.isfinite(t)) else np.zeros_like(x)
    except (NumericalError, RuntimeError, ValueError, ArithmeticError):
        return np.zeros_like(x)   # e.g. a singular tangent exactly at a bifurcation


def _unstable(problem, res, wrinkled: bool = False) -> bool:
    """Sylvester: the converged tangent has more negative eigenvalues than known zero modes.

    ``wrinkled``: a wrinkled state also has the rotation of its pattern as an exact zero
    mode (a Goldstone mode of the broken rotational symmetry) whose pivot can come out
    negative by round-off; negative pivots whose eigenvalues are numerically zero
    (:func:`fvkfem.numerics.newton.zero_modes`) do not count.
    """
    inertia = getattr(res, "inertia", None)
    offset = int(getattr(problem, "inertia_offset", 0))
    if inertia is None or inertia[1] <= offset:
        return False
    if not wrinkled:
        return True
    from fvkfem.numerics.linear import stiffness_scale
    from fvkfem.numerics.newton import zero_modes

    K, M = problem.tangent(res.x), problem.mass_matrix()
    n = inertia[1] - offset
    return zero_modes(K, M, n, stiffness_scale(K, M), offset=offset) != n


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
        """(result, method, wall time) of the checkpointed step, as solve_at returns."""
        from types import SimpleNamespace

        return SimpleNamespace(x=x, iterations=self.iterations, inertia=self.inertia), \
            self.method, 0.0


def bendability_path(problem, x0: np.ndarray, eps_start: float, eps_end: float,
                     D_of_eps: Callable[[float], float], *, center=(0.0, 0.0),
                     radii: tuple[float, float] = (0.6, 2.0), monitor_stability: bool = True,
                     first_step: float = 0.25, max_step: float = 0.5, min_step: float = 0.01,
                     log: Callable[[str], None] = print,
                     on_step: Callable[[PathStep, np.ndarray], None] | None = None,
                     start_branch: str = "axisymmetric", switch_amplitude: float | None = None,
                     onset_resolution: float = 0.02, resume: "PathResume | None" = None,
                     on_state: Callable[["PathResume", list[dict]], None] | None = None,
                     preferred_m: int | None = None
                     ) -> tuple[np.ndarray, list[PathStep], list[dict]]:
    """March log10 ε⁻¹ from eps_start to eps_end; returns (x, steps, events).

    Axisymmetric branch: Newton; the inertia of each converged tangent is checked; at the
    first negative eigenvalue the lowest modes are computed and the branch is switched
    along the critical one. Wrinkled branch: Newton from the secant predictor, accepted if
    the tangent is positive definite, else energy minimisation; a Newton that does not
    converge halves the step first (a descent only once the step is below 4·min_step). Events: onset (with the
    critical m and eigenvalues) and every change of the wrinkle number (with both m and
    the energies before/after).

    ``onset_resolution`` [decades]: a step that lands on an unstable primary state is
    rejected and halved until the last stable and the first unstable points are at most
    this far apart, so the branch switch starts close to the bifurcation (small amplitude,
    one critical pair) instead of deep in the unstable region; the event records the
    bracket.

    Checkpoint/resume hooks: ``on_state(state, events)`` is called after ``on_step`` with
    the :class:`PathResume` state of the step just recorded; ``resume=state`` (with x0 =
    that step's x) continues exactly from there (the step is not solved again; the first
    returned step repeats it and ``events`` holds only the new events).
    """
    s, s_end = math.log10(eps_start), math.log10(eps_end)
    h = first_step * (1 if s_end >= s else -1)
    x = np.array(x0, float)
    branch = start_branch
    steps: list[PathStep] = []
    events: list[dict] = []
    x_prev, s_prev = None, None
    if resume is not None:  # continue a checkpointed path: x0 is converged at resume.s
        s, h, branch = resume.s, resume.h, resume.branch
        x_prev, s_prev = resume.x_prev, resume.s_prev
        problem.set_param("D", D_of_eps(10.0**s))

    def measure(xc):
        wr, _ = wrinkle_state(problem, xc, center, *radii)
        return (wr.number, wr.amplitude) if wr is not None else (None, None)

    def solve_at(si: float, xg: np.ndarray, step: float = 0.0):
        problem.set_param("D", D_of_eps(10.0**si))
        t0 = time.perf_counter()
        if branch == "axisymmetric":
            try:
                res = newton(problem, xg)
                method = "newton"
                if monitor_stability and getattr(res, "inertia", None) is None:
                    # converged without factorising (0 iterations: e.g. the flat Lamé
                    # state of an annulus does not depend on D): the inertia is still due
                    fac = LinearSolver("auto").factorize(problem.tangent(res.x).tocsr())
                    res.inertia = fac.inertia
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
            except ConvergenceError:
                # the predictor was too far for Newton: a shorter step first (the outer
                # loop halves it); an energy descent only once steps are already short
                if abs(step) > 4 * min_step:
                    raise
                res = None
            if res is None or _unstable(problem, res, wrinkled=True):
                # a wrinkled state that lost stability (or Newton failing on short
                # steps): descend the energy to the stable state nearby, from Newton's
                # equilibrium when it converged (the descent leaves it along the
                # negative-curvature mode)
                res = descend(problem, xg if res is None else res.x)
                method = "energy-descent"
        return res, method, time.perf_counter() - t0

    # first point (on resume: the checkpointed step, not solved again)
    res, method, dt = solve_at(s, x) if resume is None else resume.first_point(x)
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
            st = stability(problem, x, center=center, radii=np.linspace(*radii, 5),
                           preferred_m=preferred_m)
            crit = st.switch_mode(preferred_m)
            ev = {"event": "onset", "eps_inv": 10.0**s, "critical_m": crit.m,
                  "bracket_eps_inv": [10.0**s_prev if s_prev is not None else None, 10.0**s],
                  "eigenvalues": [(md.m, md.value) for md in st.modes[:6]],
                  "n_negative": st.n_negative,
                  "double": [len(g) for g in st.multiplets()][:4]}
            log(f"onset of wrinkling at eps^-1 = {10.0**s:.4g}: {st.n_negative} negative "
                f"eigenvalue(s), critical m = {crit.m} (lambda = {crit.value:.3e})")
            amp = switch_amplitude if switch_amplitude is not None else \
                default_switch_amplitude(problem, x)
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
        if on_state:
            on_state(PathResume(s, float(h), branch, x_prev, s_prev, res.iterations, method,
                                getattr(res, "inertia", None)), events)
        if (s_end - s) * np.sign(h) <= 1e-12:
            break
        h = np.sign(h) * min(abs(h), abs(s_end - s))
        while True:
            s_try = s + h
            if x_prev is not None:
                xg = x + (x - x_prev) * (h / (s - s_prev))      # secant predictor
            elif branch == "wrinkled":
                # first step off a branch switch (no secant yet): tangent predictor
                xg = x + h * _tangent_predictor(problem, x, D_of_eps, s)
            else:
                xg = x
            try:
                res, method, dt = solve_at(s_try, xg, h)
                if branch == "axisymmetric" and monitor_stability and \
                        abs(h) > onset_resolution and (method == "energy-descent" or
                                                       _unstable(problem, res)):
                    h *= 0.5
                    log(f"eps^-1 = {10.0**s_try:.4g} is past the onset; stepping back to "
                        f"bracket it (step {abs(h):.3g} decades)")
                    continue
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


# ----------------------------------------------------------------------- load path
@dataclass
class LoadStep:
    """One converged point of a load path (the problem's nondimensional units)."""

    lam: float               # the parameter's value
    energy: float
    w_max: float             # max |w| over the mesh vertices
    iterations: int          # corrector (Newton) iterations
    method: str              # start | arclength | landing
    lam_dot: float           # dλ/ds of the unit tangent (scaled units); a sign change = fold
    n_negative: int | None   # unstable directions: tangent inertia minus known zero modes
    arclength: float         # Δs of the step (scaled units)
    wall_time_s: float
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class LoadResume:
    """State of :func:`load_path` after a recorded point: enough to continue it exactly.

    Scaled variables (see :func:`load_path`): ``y`` = x/σ, ``mu`` ∈ [0, 1] along the
    range, the unit tangent (``yd``, ``md``), the next arclength step ``h``, the number
    ``k`` of points so far and the inertia of the last one; ``done`` after the landing.
    """

    sigma: float
    mu: float
    h: float
    md: float
    n_negative: int | None
    k: int
    y: np.ndarray
    yd: np.ndarray
    done: bool = False


class _ScaledLoad:
    """F(σ y, λ(μ)) in the protocol of :mod:`fvkfem.numerics.continuation`.

    λ(μ) = λ₀ + μ (λ₁ − λ₀) (linear spacing) or λ₀ (λ₁/λ₀)^μ (log spacing), so the range
    is μ ∈ [0, 1]; x = σ y with σ = ‖dx/dμ‖ at the start, so that the arclength weighs
    state and parameter alike. ``norm`` is relative to ``scale`` (a force). The tangent's
    factorisation is cached for the last (y, μ); ``inertia`` is that of the last one.
    """

    def __init__(self, problem, name: str, lam0: float, lam1: float, log_spacing: bool,
                 sigma: float, scale: float):
        self.p, self.name = problem, name
        self.lam0, self.lam1, self.log_spacing = float(lam0), float(lam1), log_spacing
        self.sigma, self.scale = float(sigma), float(scale)
        self.solver = LinearSolver("auto")
        self._key: tuple | None = None
        self._fac = None

    def lam(self, mu: float) -> float:
        if self.log_spacing:
            return self.lam0 * (self.lam1 / self.lam0) ** mu
        return self.lam0 + mu * (self.lam1 - self.lam0)

    def dlam(self, mu: float) -> float:
        if self.log_spacing:
            return self.lam(mu) * math.log(self.lam1 / self.lam0)
        return self.lam1 - self.lam0

    def _set(self, mu: float) -> None:
        v = self.lam(mu)
        if self.p.get_param(self.name) != v:
            self.p.set_param(self.name, v)

    def residual(self, y: np.ndarray, mu: float) -> np.ndarray:
        self._set(mu)
        return self.p.residual(self.sigma * y)

    def solve_jacobian(self, y: np.ndarray, mu: float, rhs: np.ndarray) -> np.ndarray:
        self._set(mu)
        if self._key is None or self._key[0] != mu or not np.array_equal(self._key[1], y):
            self._fac = self.solver.factorize(self.p.tangent(self.sigma * y))
            self._key = (mu, np.array(y, copy=True))
        return self._fac.solve(rhs) / self.sigma

    def d_lambda_residual(self, y: np.ndarray, mu: float) -> np.ndarray:
        self._set(mu)
        return self.dlam(mu) * self.p.d_residual_d_param(self.sigma * y, self.name)

    def norm(self, r: np.ndarray) -> float:
        return float(np.linalg.norm(r)) / self.scale

    @property
    def inertia(self) -> tuple | None:
        return None if self._fac is None else getattr(self._fac, "inertia", None)


def _fold_estimate(mu_a: float, mu_b: float, md_a: float, md_b: float, ds: float) -> float:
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


def load_path(problem, x0: np.ndarray, name: str, lam_start: float, lam_end: float, *,
              spacing: str = "linear", initial_steps: int = 10, max_steps: int = 200,
              monitor_stability: bool = True, tol: float = 1e-9, max_iter: int = 10,
              measure: Callable[[np.ndarray], dict] | None = None,
              log: Callable[[str], None] = print,
              on_step: Callable[[LoadStep, np.ndarray], None] | None = None,
              on_state: Callable[[LoadResume, list[dict]], None] | None = None,
              resume: LoadResume | None = None
              ) -> tuple[np.ndarray, list[LoadStep], list[dict]]:
    """Continuation in a load parameter ``name`` (e.g. 'pressure', 'T_pre', 'T_edge')
    from ``lam_start`` to ``lam_end``, passing folds; returns (x, steps, events).

    Keller pseudo-arclength (the corrector and the tangent of
    :mod:`fvkfem.numerics.continuation`): with the unit tangent (ẏ, μ̇) at the last point,
    F(σ y, λ(μ)) = 0 and ẏ·(y − y₀) + μ̇ (μ − μ₀) = Δs, on the scaled range μ ∈ [0, 1]
    (λ linear or log in μ, ``spacing``) with x = σ y, σ = ‖dx/dμ‖ at the start (so
    Δs ≈ √2 Δμ initially; first Δs = √2 / ``initial_steps``, adaptive: grown after ≤ 3
    corrector iterations, shrunk after > 6, halved on failure). The step that would pass
    μ = 1 is aimed at it and ends exactly at λ = ``lam_end`` ('landing'): far from a fold
    (μ̇ > 0.2) it is a natural-parameter step, Newton at λ = ``lam_end`` from the tangent
    predictor; else (or if that fails) an arclength step, then Newton at λ = ``lam_end``
    from the interpolation of its two end points.

    Events: ``fold`` where μ̇ = dμ/ds changes sign (a limit point: the branch turns back in
    the parameter), located by the extremum of the cubic Hermite μ(s) between the two
    points; ``stability change`` where the number of negative eigenvalues of the tangent
    (PARDISO inertia at each converged point, minus ``problem.inertia_offset``) changes.
    A path that turns back below the start (μ < −0.25) or takes more than ``max_steps``
    raises ConvergenceError. ``measure(x)`` adds entries to each step's ``extra``.

    Checkpoint/resume: ``on_state(state, events)`` after ``on_step`` with the
    :class:`LoadResume` state; ``resume=state`` continues exactly from it (x0 is then
    ignored, new steps and events only are returned).
    """
    from fvkfem.numerics.continuation import StepControl, _arclength_newton, _tangent

    if lam_start == lam_end:
        raise NumericalError("load path: start and end values are equal")
    log_spacing = spacing == "log"
    if log_spacing and not (lam_start > 0 and lam_end > 0):
        raise NumericalError("load path: log spacing needs positive start and end values")
    offset = int(getattr(problem, "inertia_offset", 0))
    wdofs = problem.spaces.w_vertex_dofs() if hasattr(problem, "spaces") else None
    # force scale for relative residuals: at the larger of the two load levels
    problem.set_param(name, lam_end if abs(lam_end) >= abs(lam_start) else lam_start)
    scale = float(problem.force_scale()) if hasattr(problem, "force_scale") else 1.0
    initial = math.sqrt(2.0) / max(int(initial_steps), 1)
    control = StepControl(initial=initial, minimum=1e-4 * initial, maximum=min(1.0, 4 * initial))
    steps: list[LoadStep] = []
    events: list[dict] = []

    def w_max(x):
        _, w = problem.split(x)
        return float(np.max(np.abs(w[wdofs] if wdofs is not None else w)))

    def n_neg(inertia):
        return None if inertia is None else int(inertia[1]) - offset

    def record(x, mu_, its, method, md_, nn, ds, dt, lam_=None) -> LoadStep:
        lam_v = float(sv.lam(mu_) if lam_ is None else lam_)
        st = LoadStep(lam_v, float(problem.energy(x)), w_max(x), int(its), method,
                      float(md_), nn, float(ds), dt, dict(measure(x)) if measure else {})
        steps.append(st)
        log(f"{name} = {lam_v:.6g}  {method:9s} it = {its:2d}  ds = {ds:.3g}  "
            f"dlam/ds = {md_:+.3f}  E = {st.energy:.10e}"
            + (f"  negative eigenvalues = {nn}" if nn is not None and monitor_stability else ""))
        if on_step:
            on_step(st, x)
        return st

    t0 = time.perf_counter()
    if resume is not None:
        if resume.done:
            problem.set_param(name, float(lam_end))
            return np.array(x0, float), [], []
        sv = _ScaledLoad(problem, name, lam_start, lam_end, log_spacing, resume.sigma, scale)
        y, mu, yd, md, h = (np.array(resume.y, float), float(resume.mu),
                            np.array(resume.yd, float), float(resume.md), float(resume.h))
        nn_prev, k = resume.n_negative, int(resume.k)
    else:
        problem.set_param(name, float(lam_start))
        res = newton(problem, x0)
        sv = _ScaledLoad(problem, name, lam_start, lam_end, log_spacing, 1.0, scale)
        z = sv.solve_jacobian(res.x, 0.0, sv.d_lambda_residual(res.x, 0.0))   # -dx/dμ
        sv.sigma = float(np.linalg.norm(z)) or 1.0
        y, mu = res.x / sv.sigma, 0.0
        # unit tangent (ẏ, μ̇) ∝ (−z/σ, 1), μ increasing (what _tangent gives, without
        # factorising the same tangent again)
        nrm = math.sqrt(float((z / sv.sigma) @ (z / sv.sigma)) + 1.0)
        yd, md = -z / sv.sigma / nrm, 1.0 / nrm
        h = control.initial
        nn_prev, k = n_neg(sv.inertia), 1
        record(sv.sigma * y, mu, res.iterations, "start", md, nn_prev, 0.0,
               time.perf_counter() - t0)
        if on_state:
            on_state(LoadResume(sv.sigma, mu, h, md, nn_prev, k, y, yd), events)
    def finish(x, its, inertia, ds, t0):
        """Record the end point (λ = lam_end exactly) and return."""
        nn_end = nn_prev
        if monitor_stability:
            if inertia is None:
                inertia = LinearSolver("auto").factorize(problem.tangent(x)).inertia
            nn_end = n_neg(inertia)
            if nn_end is not None and nn_prev is not None and nn_end != nn_prev:
                events.append({"event": "stability change", "lam": float(lam_end),
                               "bracket_lam": [float(sv.lam(mu)), float(lam_end)],
                               "from": nn_prev, "to": nn_end, "step": k})
        record(x, 1.0, its, "landing", md, nn_end, ds, time.perf_counter() - t0,
               lam_=float(lam_end))
        if on_state:
            on_state(LoadResume(sv.sigma, 1.0, h, md, nn_end, k + 1, x / sv.sigma, yd,
                                done=True), events)
        return x, steps, events

    while mu < 1.0 - 1e-9:
        if k > max_steps:
            raise ConvergenceError(f"load path: {max_steps} steps without reaching "
                                   f"{name} = {lam_end:g} (at {sv.lam(mu):g})", iterations=k)
        t0 = time.perf_counter()
        if md > 0 and mu + h * md > 1.0:
            h = (1.0 - mu) / md          # aim the predictor at the end of the range
            if md > 0.2:
                # far from a fold: the last step is a natural-parameter one, Newton at
                # λ = lam_end from the tangent predictor
                problem.set_param(name, float(lam_end))
                try:
                    res = newton(problem, sv.sigma * (y + h * yd), max_iter=15)
                except ConvergenceError as exc:
                    log(f"natural-parameter end step failed ({exc}); arclength instead")
                else:
                    return finish(res.x, res.iterations, res.inertia, h, t0)
        while True:
            try:
                yn, mn, its, _ = _arclength_newton(sv, y + h * yd, mu + h * md, y, mu, yd, md,
                                                   h, tol=tol, max_iter=max_iter)
                break
            except ConvergenceError as exc:
                h *= control.shrink
                log(f"arclength step failed at {name} = {sv.lam(mu):.6g} ({exc}); "
                    f"step halved to {h:.3g}")
                if h < control.minimum:
                    problem.set_param(name, sv.lam(mu))
                    raise ConvergenceError(f"load path stalled at {name} = {sv.lam(mu):.6g} "
                                           f"(arclength step below {control.minimum:.3g})",
                                           iterations=getattr(exc, "iterations", None),
                                           residual=getattr(exc, "residual", None))
        ydn, mdn = _tangent(sv, yn, mn, (yd, md))
        nn, ds = n_neg(sv.inertia), h
        if md * mdn < 0:
            mf = _fold_estimate(mu, mn, md, mdn, ds)
            ev = {"event": "fold", "lam": float(sv.lam(mf)),
                  "bracket_lam": [float(sv.lam(mu)), float(sv.lam(mn))],
                  "kind": "maximum" if md > 0 else "minimum", "step": k,
                  "note": "limit point: d(parameter)/ds changes sign (location: extremum "
                          "of the cubic Hermite interpolant between the two points)"}
            events.append(ev)
            log(f"fold ({ev['kind']} of {name}) at {name} ~ {ev['lam']:.6g}")
        if monitor_stability and nn is not None and nn_prev is not None and nn != nn_prev:
            events.append({"event": "stability change", "lam": float(sv.lam(mn)),
                           "bracket_lam": [float(sv.lam(mu)), float(sv.lam(mn))],
                           "from": nn_prev, "to": nn, "step": k})
            log(f"stability change at {name} ~ {sv.lam(mn):.6g}: {nn_prev} -> {nn} "
                f"negative eigenvalue(s)")
        if mn >= 1.0 - 1e-9:
            # passed the end: Newton at λ = lam_end from the interpolation of the two points
            tt = (1.0 - mu) / (mn - mu)
            problem.set_param(name, float(lam_end))
            res = newton(problem, sv.sigma * (y + tt * (yn - y)))
            y, yd, md, nn_prev = yn, ydn, mdn, nn
            return finish(res.x, its + res.iterations, res.inertia, ds, t0)
        y, mu, yd, md, nn_prev = yn, mn, ydn, mdn, nn
        k += 1
        h = abs(control.next(h, its))
        if mu < -0.25:
            raise ConvergenceError(f"load path turned back below the start ({name} = "
                                   f"{sv.lam(mu):.6g}) without reaching {lam_end:g}",
                                   iterations=k)
        record(sv.sigma * y, mu, its, "arclength", md, nn, ds, time.perf_counter() - t0)
        if on_state:
            on_state(LoadResume(sv.sigma, mu, h, md, nn, k, y, yd), events)
    problem.set_param(name, float(lam_end))   # resumed at the end already
    return sv.sigma * y, steps, events
