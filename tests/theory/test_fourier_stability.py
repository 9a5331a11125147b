"""Per-m stability operator against classical buckling loads and the Lamé annulus.

References: clamped circular plate under uniform radial compression buckles at
N_cr = j_{1,1}² D/a² (j_{1,1} the first zero of J1, 14.682; Timoshenko & Gere §9.2);
simply supported (ν = 0.3) at the root of the Bessel characteristic equation
k J0(k) − (1−ν) J1(k) = 0, k² = N a²/D (4.198). Both are computed here with scipy.special.
"""

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import j0, j1, jn_zeros

from fvkfem.theory.fourier_stability import (AxisymmetricState, RadialMesh, fourier_stability,
                                             graded_nodes, lowest_modes, neutral_parameter)


def uniform(P, slope, nu=0.3, inplane="clamped", Y=1e4):
    c = lambda r: -P * np.ones_like(r)  # noqa: E731
    z = lambda r: np.zeros_like(r)  # noqa: E731
    return AxisymmetricState(c, c, z, Y=Y, D=1.0, nu=nu, r_out=1.0,
                             inplane_outer=inplane, slope_outer=slope)


@pytest.mark.parametrize("slope,nu,exact", [
    ("clamped", 0.3, jn_zeros(1, 1)[0] ** 2),
    ("free", 0.3, brentq(lambda k: k * j0(k) - 0.7 * j1(k), 1.0, 3.0) ** 2),
])
def test_plate_buckling_load(slope, nu, exact):
    errs = []
    for n in (10, 20, 40):
        nodes = np.linspace(0, 1, n + 1)
        Pc, m = neutral_parameter(lambda P: uniform(P, slope, nu), [0, 1, 2], (1.0, 40.0),
                                  nodes=nodes, xtol=1e-12)
        assert m == 0
        errs.append(abs(Pc - exact) / exact)
    rate = np.polyfit(np.log([10, 20, 40]), np.log(errs), 1)[0]
    assert -rate > 3.0  # Hermite cubics: eigenvalue error O(h^4) (measured ~4)
    assert errs[-1] < 1e-6


def test_buckling_values_match_handbook_numbers():
    assert jn_zeros(1, 1)[0] ** 2 == pytest.approx(14.68, abs=0.005)
    k = brentq(lambda k: k * j0(k) - 0.7 * j1(k), 1.0, 3.0)
    assert k**2 == pytest.approx(4.198, abs=0.001)


def test_higher_m_are_stiffer_and_tension_is_stable():
    res = fourier_stability(uniform(-5.0, "clamped"), range(0, 6), nodes=np.linspace(0, 1, 31))
    assert res.stable
    lam = res.lambda_min
    assert np.all(np.diff(lam[1:]) > 0)


def test_load_controlled_rigid_modes_removed():
    st = uniform(-1.0, "free", inplane="load")  # tension 1, traction edge: rigid in-plane modes
    mesh = RadialMesh(np.linspace(0, 1, 21))
    for m in (0, 1):
        md = lowest_modes(st, mesh, m, k=1)
        assert md.lambda_min > 1e-3


def lame(T_in, T_out, r_in, r_out, D, nu=0.3):
    """Lamé stresses for tensile tractions T_in at r_in and T_out at r_out."""
    A = (T_out * r_out**2 - T_in * r_in**2) / (r_out**2 - r_in**2)
    B = (T_in - T_out) * r_in**2 * r_out**2 / (r_out**2 - r_in**2)
    return AxisymmetricState(lambda r: A + B / r**2, lambda r: A - B / r**2,
                             lambda r: np.zeros_like(r), Y=1e4, D=D, nu=nu, r_out=r_out,
                             r_in=r_in, inplane_outer="load", slope_outer="free")


def _annulus_onsets(Ds, m_values):
    r_in, r_out = 1.0, 4.0
    tau_c = 2 * r_out**2 / (r_in**2 + r_out**2)
    nodes = graded_nodes(r_in, r_out, h_max=0.03, h_edge=0.01, growth=1.1)
    out = [neutral_parameter(lambda t: lame(t, 1.0, r_in, r_out, D), m_values,
                             (tau_c * 1.0001, 3 * tau_c), nodes=nodes, xtol=1e-5)
           for D in Ds]
    return tau_c, np.array([t for t, _ in out]), np.array([m for _, m in out])


def test_lame_annulus_onset_approaches_tension_field_limit():
    """Onset ratio tau = T_in/T_out -> tau_c as D -> 0, slowly (design: about eps^{1/4});
    the critical m grows about like eps^{-3/8}. Measured here: slopes 0.27 and 0.37."""
    Ds = np.array([1e-2, 1e-3, 1e-4])
    tau_c, tau, m = _annulus_onsets(Ds, range(2, 40))
    excess = tau - tau_c
    assert np.all(excess > 0) and np.all(np.diff(excess) < 0)
    slope = np.polyfit(np.log(Ds), np.log(excess), 1)[0]
    assert 0.2 < slope < 0.35
    assert excess[-1] < 0.3  # absolute: within 15 % of tau_c at D = 1e-4
    m_slope = -np.polyfit(np.log(Ds), np.log(m), 1)[0]
    assert 0.3 < m_slope < 0.45


@pytest.mark.slow
def test_lame_annulus_onset_four_decades():
    Ds = np.array([1e-2, 1e-3, 1e-4, 1e-5])
    tau_c, tau, m = _annulus_onsets(Ds, range(2, 90))
    slope = np.polyfit(np.log(Ds), np.log(tau - tau_c), 1)[0]
    m_slope = -np.polyfit(np.log(Ds), np.log(m), 1)[0]
    assert 0.2 < slope < 0.35 and 0.3 < m_slope < 0.45
