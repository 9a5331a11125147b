"""Continuation on the 1D Bratu problem u'' + λ e^u = 0, u(0) = u(1) = 0.

Reference (closed form): u(x) = -2 ln[cosh((x - 1/2) θ/2) / cosh(θ/4)] with
θ = sqrt(2λ) cosh(θ/4); the fold is at λ* = 3.513830719 (the maximum of
λ(θ) = θ²/(2 cosh²(θ/4)), computed below, not typed in).
"""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.optimize import brentq, minimize_scalar

from fvkfem.numerics.continuation import (StepControl, natural_parameter,
                                          pseudo_arclength)


class Bratu:
    def __init__(self, n):
        self.n, self.h = n, 1.0 / (n + 1)
        self.x = np.linspace(self.h, 1 - self.h, n)
        e = np.ones(n)
        self.L = sp.diags([e[:-1], -2 * e, e[:-1]], [-1, 0, 1], format="csc") / self.h**2

    def residual(self, u, lam):
        return self.L @ u + lam * np.exp(u)

    def solve_jacobian(self, u, lam, rhs):
        return spla.spsolve(sp.csc_matrix(self.L + sp.diags(lam * np.exp(u))), rhs)

    def d_lambda_residual(self, u, lam):
        return np.exp(u)


def exact(x, lam):
    th = brentq(lambda t: t - np.sqrt(2 * lam) * np.cosh(t / 4), 1e-9, 4.0)  # lower branch
    return -2 * np.log(np.cosh((x - 0.5) * th / 2) / np.cosh(th / 4))


def test_natural_parameter_matches_closed_form_lower_branch():
    p = Bratu(400)
    seen = []
    path = natural_parameter(p, np.zeros(p.n), 0.0, 3.0,
                             step=StepControl(0.5, 1e-4, 1.0),
                             callback=lambda k, u, lam, info: seen.append(lam))
    assert path[-1].lam == pytest.approx(3.0, abs=1e-12)
    err = np.max(np.abs(path[-1].x - exact(p.x, 3.0)))
    assert err < 5e-5  # O(h^2) finite differences, h = 1/401
    assert len(seen) == len(path)


def test_arclength_passes_the_fold():
    # fold of the continuous problem, from the closed form: maximise λ(θ) with 2λ = θ²/cosh²(θ/4)
    res = minimize_scalar(lambda t: -(t / np.cosh(t / 4)) ** 2 / 2, bounds=(1, 10),
                          method="bounded", options={"xatol": 1e-12})
    lam_star = -res.fun
    assert lam_star == pytest.approx(3.5138307, abs=1e-6)  # Bratu's classical value
    p = Bratu(300)
    path = pseudo_arclength(p, np.zeros(p.n), 0.5, step=StepControl(0.2, 1e-5, 0.5),
                            lam_bounds=(0.0, 4.0), max_steps=400)
    lams = np.array([pt.lam for pt in path])
    lam_dot = np.array([pt.info["lam_dot"] for pt in path])
    assert lams.max() == pytest.approx(lam_star, rel=2e-4)  # discretisation O(h^2)
    assert (lam_dot > 0).any() and (lam_dot < 0).any()  # went round the fold
    # upper branch reached: the max of u exceeds the fold value (~1.39) clearly
    assert max(pt.x.max() for pt in path) > 2.0
