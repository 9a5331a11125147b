"""Linear buckling of a circular plate under uniform radial compression N (flat state).

The w-block of the tangent at the flat state with isotropic membrane stress T is
D K_b + T K_g (K_g: int grad(Ew).grad(Ew)); buckling at T = -N_cr with
K_b phi = lambda K_g phi. Exact: clamped N_cr a^2/D = j_{1,1}^2 = 14.682 (j_{1,1} first zero
of J1), simply supported (nu = 0.3): 4.198. Checks the geometric stiffness through the
enriched membrane coupling, i.e. the mechanism of wrinkling.
"""

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from scipy.special import jn_zeros
from skfem import MeshTri

from fvkfem.fem import BoundaryConditions, FvKProblem


def _ncr(n, slope, nu=0.3):
    m = MeshTri.init_circle(n)
    blocks = []
    for T in (0.0, -1.0):
        P = FvKProblem(m, Y=1.0, nu=nu, D=1.0,
                       bc=BoundaryConditions("clamped", pretension=T, slope=slope))
        K = P.tangent(P.initial_state()).tocsr()
        iw = np.nonzero(P.free_dofs >= P.Nu)[0]
        blocks.append(K[iw][:, iw])
    Kb = blocks[0]
    Kg = blocks[0] - blocks[1]           # = K_g (T = -1 subtracts it)
    mu = spla.eigsh(Kg.tocsc(), k=1, M=Kb.tocsc(), which="LA", return_eigenvectors=False)
    return 1.0 / mu[0], m.param()


@pytest.mark.parametrize("slope,exact", [("clamped", jn_zeros(1, 1)[0] ** 2),
                                         ("free", 4.198)])
def test_buckling_load(slope, exact):
    vals, hs = zip(*(_ncr(n, slope) for n in (2, 3, 4)))
    err = (np.array(vals) - exact) / exact
    rate = np.polyfit(np.log(hs), np.log(np.abs(err)), 1)[0]
    print(f"buckling {slope}: N_cr a^2/D = {vals}, exact {exact:.4f}, rel err {err}, rate {rate:.2f}")
    assert abs(err[-1]) < 3e-2
    assert 1.5 < rate < 2.5
    assert np.all(np.diff(vals) > 0)          # from below (geometric stiffness consistent)
    rich = vals[-1] + (vals[-1] - vals[-2]) / (2.0 ** rate - 1.0)
    assert abs(rich - exact) < 5e-3 * exact
