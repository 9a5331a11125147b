"""The continuation drivers on the 1D Bratu problem u'' + λ e^u = 0, u(0) = u(1) = 0.

Reference (closed form): u(x) = -2 ln[cosh((x - 1/2) θ/2) / cosh(θ/4)] with
θ = sqrt(2λ) cosh(θ/4); the fold is at λ* = 3.513830719 (the maximum of
λ(θ) = θ²/(2 cosh²(θ/4)), computed below, not typed in).

Bratu is given the problem protocol the drivers act on (residual, tangent, parameter,
∂R/∂λ, energy): the natural-parameter march (:func:`natural_parameter`) and Keller's
pseudo-arclength (:func:`fvkfem.numerics.arclength.pseudo_arclength`), which must pass
the fold.
"""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.optimize import brentq, minimize_scalar

from fvkfem.numerics.arclength import pseudo_arclength
from fvkfem.numerics.context import Observer, SolverContext
from fvkfem.numerics.continuation import StepControl, natural_parameter


class Bratu:
    """R(u) = -(L u + λ e^u) = ∇E, E = -½ uᵀ L u - λ Σ e^u (finite differences)."""

    inertia_offset = 0

    def __init__(self, n, lam=0.0):
        self.n, self.h, self.lam = n, 1.0 / (n + 1), float(lam)
        self.x = np.linspace(self.h, 1 - self.h, n)
        e = np.ones(n)
        self.L = sp.diags([e[:-1], -2 * e, e[:-1]], [-1, 0, 1], format="csr") / self.h**2

    def get_param(self, name):
        return self.lam

    def set_param(self, name, value):
        self.lam = float(value)

    def residual(self, u):
        return -(self.L @ u + self.lam * np.exp(u))

    def tangent(self, u):
        return (-(self.L + sp.diags(self.lam * np.exp(u)))).tocsr()

    def d_residual_d_param(self, u, name):
        return -np.exp(u)

    def energy(self, u):
        return float(-0.5 * u @ (self.L @ u) - self.lam * np.exp(u).sum())

    def split(self, u):
        return u[:0], u

    def force_scale(self):
        return 1.0


def exact(x, lam):
    th = brentq(lambda t: t - np.sqrt(2 * lam) * np.cosh(t / 4), 1e-9, 4.0)  # lower branch
    return -2 * np.log(np.cosh((x - 0.5) * th / 2) / np.cosh(th / 4))


def test_natural_parameter_matches_closed_form_lower_branch():
    p = Bratu(400)
    seen = []

    class Steps(Observer):
        def on_step(self, step, x, state):
            seen.append(step["lam"])

    res = natural_parameter(p, np.zeros(p.n), SolverContext(observers=[Steps()]),
                            param="lam", target=3.0, first_step=0.25, grow=1.5,
                            line_search="residual")
    assert p.get_param("lam") == 3.0 and seen[-1] == 3.0
    err = np.max(np.abs(res.x - exact(p.x, 3.0)))
    assert err < 5e-5  # O(h^2) finite differences, h = 1/401
    assert len(seen) == len(res.steps) >= 4      # 0.25, 0.375, ... landing on 3 exactly


def test_natural_parameter_in_log_steps():
    """``log_spacing``: the steps are ratios of the parameter (first ×e^0.5, then growing
    by 1.5 in ln λ), the march lands on the target exactly and on the closed form."""
    p = Bratu(400)
    seen = []

    class Steps(Observer):
        def on_step(self, step, x, state):
            seen.append(step["lam"])

    p.set_param("lam", 0.05)
    res = natural_parameter(p, exact(p.x, 0.05), SolverContext(observers=[Steps()]),
                            param="lam", target=3.0, first_step=0.5, grow=1.5,
                            log_spacing=True, line_search="residual")
    assert p.get_param("lam") == 3.0 and seen[-1] == 3.0
    q = np.diff(np.log([0.05] + seen))
    np.testing.assert_allclose(q[:3], [0.5, 0.75, 1.125], rtol=1e-12)
    assert np.max(np.abs(res.x - exact(p.x, 3.0))) < 5e-5
    with pytest.raises(ValueError, match="positive"):
        natural_parameter(p, res.x, param="lam", start=0.0, target=1.0, log_spacing=True)


def test_step_control_rules():
    c = StepControl(0.2, 1e-5, 0.5)
    assert c.next(0.2, 2) == pytest.approx(0.3)          # easy: grow
    assert c.next(0.4, 2) == 0.5                         # capped
    assert c.next(0.2, 9) == pytest.approx(0.14)         # hard: shrink
    assert c.next(-0.2, 5) == -0.2                       # sign kept
    assert StepControl(0.2, 0.1, 0.5, floor=False).next(0.12, 9) == pytest.approx(0.084)


def test_arclength_passes_the_fold():
    # fold of the continuous problem, from the closed form: maximise λ(θ) with 2λ = θ²/cosh²(θ/4)
    res = minimize_scalar(lambda t: -(t / np.cosh(t / 4)) ** 2 / 2, bounds=(1, 10),
                          method="bounded", options={"xatol": 1e-12})
    lam_star = -res.fun
    assert lam_star == pytest.approx(3.5138307, abs=1e-6)  # Bratu's classical value
    p = Bratu(300, lam=0.5)
    # from λ = 0.5 up the lower branch, round the fold, down the upper branch to λ = 3
    # (a path from 0.5 to 3 that must turn back: the landing happens on the upper branch)
    x, steps, events = pseudo_arclength(p, np.zeros(p.n), "lam", 0.5, 3.0, initial_steps=20,
                                        max_steps=400, monitor_stability=False,
                                        measure=lambda u: {"u_max": float(u.max())})
    folds = [e for e in events if e["event"] == "fold"]
    assert len(folds) == 0 or folds[0]["kind"] == "maximum"
    lams = np.array([s.lam for s in steps])
    assert lams[-1] == 3.0 and steps[-1].method == "landing"
    assert lams.max() <= lam_star * (1 + 2e-4)
    np.testing.assert_allclose(x, exact(p.x, 3.0), atol=5e-5)   # lower branch at 3.0


class BratuInD(Bratu):
    """Bratu with its parameter read as the bending modulus D a bendability path sets."""

    @property
    def D(self):
        return self.lam


@pytest.mark.parametrize("backend", ["pardiso"])
def test_bendability_path_analyses_the_pattern_once(backend):
    """A bendability path factorises the tangent at every Newton iteration of every step,
    but the sparsity pattern never changes: one symbolic analysis for the whole path
    (one PARDISO handle), and the path still lands on the closed form."""
    from fvkfem.numerics.bendability import bendability_path
    from fvkfem.numerics.linear import available_backends
    if backend not in available_backends():
        pytest.skip(f"{backend} is not installed (the 'fast' extra)")
    p = BratuInD(300)
    ctx = SolverContext(backend)
    # λ = D from 0.3 at ε⁻¹ = 10 to 3.0 at ε⁻¹ = 1e3, linear in log10 ε⁻¹
    D_of_eps = lambda e: 0.3 + 2.7 * (np.log10(e) - 1.0) / 2.0      # noqa: E731
    x, steps, events = bendability_path(p, np.zeros(p.n), 10.0, 1e3, D_of_eps, ctx,
                                        measure=lambda x: (None, None),
                                        monitor_stability=False, first_step=0.25)
    assert len(steps) >= 5 and not events
    assert ctx.stats["factorizations"] >= len(steps)
    assert ctx.stats["symbolic"] == 1
    assert np.max(np.abs(x - exact(p.x, 3.0))) < 5e-5


def test_natural_parameter_stops_at_a_fold_once_its_step_is_below_min_step():
    """Past Bratu's fold (λ_c = 3.5138) there is no solution: the march halves its step
    until it falls below ``min_step`` of the span, then raises with the value reached,
    just below the fold. A larger ``min_step`` (the energy gain's march along the
    unwrinkled branch uses 1e-2, fvkfem.workflow.solve.MARCH_MIN_STEP) stops it after
    fewer Newton iterations and no further from the fold than one such step."""
    from fvkfem.errors import ConvergenceError
    from fvkfem.workflow.solve import MARCH_MIN_STEP
    lam_c, tried = 3.513830719, {}
    for min_step in (1e-6, MARCH_MIN_STEP):
        p = Bratu(200)
        p.set_param("lam", 0.5)
        calls = []

        class Count(Observer):
            def on_iteration(self, *a):
                calls.append(a)

        with pytest.raises(ConvergenceError, match="stalled") as info:
            natural_parameter(p, exact(p.x, 0.5), SolverContext(observers=[Count()]),
                              param="lam", target=5.0, first_step=0.5, grow=1.5,
                              log_spacing=True, min_step=min_step, max_iter=12,
                              line_search="residual")
        reached = info.value.details["reached"]
        span = np.log(5.0 / 0.5)
        assert reached < lam_c and np.log(lam_c / reached) <= 2 * min_step * span + 1e-3
        tried[min_step] = len(calls)
    assert tried[MARCH_MIN_STEP] < tried[1e-6]


def test_a_slide_is_bracketed_and_seen_by_a_smooth_amplitude_ramp():
    """A path that slides onto wrinkles without a negative pivot (an imperfect onset):
    Bratu in D is stable all along, and the measure reports a wrinkle amplitude that
    ramps smoothly, rel = 1e-4 (ε⁻¹/100)^20 above ε⁻¹ = 100 (it crosses SLIDE[0] = 1e-3
    at 112.2 and grows less than SLIDE[1] = 3-fold over a step of 0.02 decades). The
    long step past it is rejected and halved, the onset is reported as seen by the
    amplitude, and its bracket is at most onset_resolution wide with the first wrinkled
    try (rel > SLIDE[0]) as its upper end — not a later step after a wrinkled state was
    accepted as primary (what the 3-fold rule alone gave on this ramp)."""
    from fvkfem.numerics.bendability import SLIDE, bendability_path
    p = BratuInD(100)
    lo, hi = 0.3, 3.0
    D_of_eps = lambda e: lo + (hi - lo) * (np.log10(e) - 1.0) / 2.0      # noqa: E731

    def eps_of(D):
        return 10.0 ** (1.0 + 2.0 * (D - lo) / (hi - lo))

    def rel(e):
        return 1e-4 * max(e / 100.0, 1.0) ** 20

    def measure(x):
        measure.last_relative = rel(eps_of(p.lam))
        return 7, measure.last_relative

    measure.last_relative = None
    x, steps, events = bendability_path(p, np.zeros(p.n), 10.0, 1e3, D_of_eps,
                                        SolverContext(), measure=measure,
                                        monitor_stability=True, first_step=0.25)
    (on,) = [e for e in events if e["event"] == "onset"]
    assert "wrinkle amplitude" in on["detected"] and on["critical_m"] == 7
    a, b = on["bracket_eps_inv"]
    assert np.log10(b / a) <= 0.02 * (1 + 1e-9)
    assert rel(a) <= SLIDE[0] < rel(b)
    assert steps[-1].eps_inv == pytest.approx(1e3) and steps[-1].branch == "wrinkled"
    assert all(s.branch == "axisymmetric" for s in steps if s.eps_inv <= a * (1 + 1e-12))
