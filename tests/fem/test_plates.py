"""Linear circular plates with the FvK machinery (tangent at the flat state = linear plate).

One Newton step from the flat state solves the linear problem exactly: at w = 0 the
tangent decouples into K_uu and D K_bend + N0 geometric stiffness, so w(0) of that step is
the linear plate (or pre-tensioned plate) solution.

Meshes: skfem MeshTri.init_circle(n), a polygon inscribed in the unit circle; the polygon
approximation of the boundary is itself an O(h^2) error (area deficit ~ pi^2/(3 n_b^2) for
n_b boundary edges), the same order as Morley's pointwise error, so the measured rate is
the combined rate. Rates are fitted by least squares of log|err| vs log h over >= 3 meshes.
"""

import numpy as np
import pytest
from scipy.special import i0e, i1e
from skfem import MeshTri

from fvkfem.fem import BoundaryConditions, FvKProblem, UniformPressure
from fvkfem.numerics.linear import LinearSolver

NU = 0.3


def _one_step(P, x0):
    r, K = P.residual_and_tangent(x0)
    return x0 - LinearSolver().factorize(K).solve(r)


def _fit_rate(h, err):
    return np.polyfit(np.log(h), np.log(np.abs(err)), 1)[0]


def _center_w(refs, slope, D=1.0, q=1.0, T=0.0, element="morley"):
    hs, ws = [], []
    for n in refs:
        m = MeshTri.init_circle(n)
        P = FvKProblem(m, Y=1.0, nu=NU, D=D, loads=[UniformPressure(q)],
                       bc=BoundaryConditions("clamped", pretension=T, slope=slope),
                       element=element)
        x = _one_step(P, P.initial_state())
        hs.append(m.param())
        ws.append(P.w_at_vertex(x, (0.0, 0.0)))
    return np.array(hs), np.array(ws)


@pytest.mark.parametrize("slope,exact,max_err", [
    ("clamped", -1.0 / 64.0, 3e-2),                       # w(0) = -q a^4/(64 D)
    ("free", -(5 + NU) / (64 * (1 + NU)), 1e-2),          # simply supported
])
def test_linear_plate_center_deflection(slope, exact, max_err):
    h, w = _center_w([2, 3, 4], slope)
    err = (w - exact) / abs(exact)
    rate = _fit_rate(h, err)
    print(f"{slope}: h={h}, rel.err={err}, rate={rate:.3f}")
    assert 1.8 <= rate <= 2.3
    assert abs(err[-1]) <= max_err
    # monotone refinement (errors shrink by ~4x per halving)
    assert np.all(np.abs(err[1:]) < 0.35 * np.abs(err[:-1]))
    # Richardson extrapolation (rate 2, h halves) lands on the closed form
    w_rich = (4 * w[-1] - w[-2]) / 3
    assert abs(w_rich - exact) <= 2e-3 * abs(exact)


@pytest.mark.slow
@pytest.mark.parametrize("slope,exact", [("clamped", -1.0 / 64.0),
                                         ("free", -(5 + NU) / (64 * (1 + NU)))])
def test_linear_plate_center_deflection_fine(slope, exact):
    h, w = _center_w([3, 4, 5, 6], slope)
    err = (w - exact) / abs(exact)
    rate = _fit_rate(h, err)
    print(f"{slope} (fine): h={h}, rel.err={err}, rate={rate:.3f}")
    assert 1.9 <= rate <= 2.15
    assert abs(err[-1]) <= 2e-3


def pretensioned_clamped_center(q, T, D, a=1.0):
    """w(0) of D lap^2 w - T lap w = -q on r < a, w = w' = 0 at r = a.

    w = A + B I0(k r) + q r^2/(4T), k = sqrt(T/D):
    w'(a) = 0 -> B = -q a / (2 T k I1(k a)); w(a) = 0 -> A = -B I0(ka) - q a^2/(4T);
    w(0) = A + B = q a (I0(ka) - 1) / (2 T k I1(ka)) - q a^2 / (4T).
    """
    k = np.sqrt(T / D)
    ka = k * a
    ratio = (i0e(ka) - np.exp(-ka)) / i1e(ka)          # (I0 - 1)/I1, overflow-safe
    return q * a * ratio / (2 * T * k) - q * a ** 2 / (4 * T)


def test_closed_form_limits():
    # T -> 0: the plate value -q/(64 D); T -> inf: the membrane value -q/(4T)
    assert pretensioned_clamped_center(1.0, 1e-6, 1.0) == pytest.approx(-1 / 64, rel=1e-4)
    assert pretensioned_clamped_center(1.0, 1e4, 1e-6) == pytest.approx(-1 / 4e4, rel=1e-2)


def test_pretensioned_plate_center_deflection():
    D, T, q = 1e-2, 0.25, 1e-3          # k a = 5: bending and tension both matter
    exact = pretensioned_clamped_center(q, T, D)
    h, w = _center_w([2, 3, 4], "clamped", D=D, q=q, T=T)
    err = (w - exact) / abs(exact)
    rate = _fit_rate(h, err)
    print(f"pretensioned: exact={exact:.6e}, h={h}, rel.err={err}, rate={rate:.3f}")
    assert 1.7 <= rate <= 2.4
    assert abs(err[-1]) <= 2.5e-2
    w_rich = (4 * w[-1] - w[-2]) / 3
    assert abs(w_rich - exact) <= 3e-3 * abs(exact)


def test_enriching_operator_reproduces_quadratics():
    from fvkfem.fem.spaces import make_spaces
    S = make_spaces(MeshTri.init_circle(2))
    f = lambda x: 1 + 2 * x[0] - x[1] + 0.5 * x[0] ** 2 - 0.3 * x[0] * x[1] + 0.7 * x[1] ** 2
    wm = S.basis_w.project(f)          # Morley contains P2: the projection is exact
    X = S.basis_c.doflocs
    assert np.abs(S.E @ wm - f(X)).max() < 1e-12


def test_tension_dominated_robustness():
    """sqrt(D/T) = 1e-3 a, far below h: the enriched membrane coupling stays accurate,
    the element-wise (broken) Morley gradient does not (Nilssen-Tai-Winther)."""
    T, q, ka = 0.25, 1e-3, 1000.0
    D = T / ka ** 2
    exact = pretensioned_clamped_center(q, T, D)
    m = MeshTri.init_circle(4)
    out = {}
    for mode in ("enriched", "broken"):
        P = FvKProblem(m, Y=1.0, nu=NU, D=D, loads=[UniformPressure(q)],
                       bc=BoundaryConditions("clamped", pretension=T), membrane_w=mode)
        x = _one_step(P, P.initial_state())
        out[mode] = (P.w_at_vertex(x) - exact) / abs(exact)
    print("tension-dominated rel. errors:", out)
    assert abs(out["enriched"]) < 0.08
    assert abs(out["broken"]) > 0.5


# ----------------------------------------------------------------------------- HHJ
@pytest.mark.parametrize("slope,exact,rate_win,max_err", [
    ("clamped", -1.0 / 64.0, (1.8, 2.3), 5e-3),
    # simply supported on the inscribed polygon: HHJ's s_nn = 0 on the chords converges
    # only at O(h) (no curved-boundary correction; cf. Arnold-Walker 2020)
    ("free", -(5 + NU) / (64 * (1 + NU)), (0.9, 1.6), 3.5e-2),
])
def test_hhj_plate_center_deflection(slope, exact, rate_win, max_err):
    h, w = _center_w([2, 3, 4], slope, element="hhj")
    err = (w - exact) / abs(exact)
    rate = _fit_rate(h, err)
    print(f"HHJ {slope}: h={h}, rel.err={err}, rate={rate:.3f}")
    assert rate_win[0] <= rate <= rate_win[1]
    assert abs(err[-1]) <= max_err


@pytest.mark.parametrize("ka,max_err", [(5.0, 4e-3), (1000.0, 2e-3)])
def test_hhj_pretensioned_plate(ka, max_err):
    """HHJ's w is H1-conforming: robust in the tension-dominated limit by construction."""
    T, q = 0.25, 1e-3
    D = T / ka ** 2
    exact = pretensioned_clamped_center(q, T, D)
    h, w = _center_w([3, 4], "clamped", D=D, q=q, T=T, element="hhj")
    err = (w - exact) / abs(exact)
    print(f"HHJ pretensioned ka={ka}: rel.err={err}")
    assert abs(err[-1]) <= max_err
