"""The fast P2 sampler agrees with skfem's own probes (the slow reference)."""

import numpy as np
from skfem import Basis, ElementTriP2, MeshTri

from fvkfem.analysis.sampling import P2Sampler


def test_matches_skfem_probes():
    m = MeshTri.init_circle(4)
    b = Basis(m, ElementTriP2())
    rng = np.random.default_rng(1)
    v = rng.normal(size=b.N)
    r = 0.95 * np.sqrt(rng.uniform(size=300))
    th = rng.uniform(0, 2 * np.pi, 300)
    x = np.vstack([r * np.cos(th), r * np.sin(th)])
    np.testing.assert_allclose(P2Sampler(b)(v, x), b.probes(x) @ v, rtol=1e-10, atol=1e-12)


def test_quadratics_reproduced_exactly():
    m = MeshTri.init_circle(3)
    b = Basis(m, ElementTriP2())
    f = lambda x: 1 + x[0] - 2 * x[1] + 3 * x[0] * x[1] - x[0] ** 2  # noqa: E731
    v = b.project(f)
    x = np.array([[0.1, -0.3, 0.5], [0.2, 0.4, -0.6]])
    np.testing.assert_allclose(P2Sampler(b)(v, x), f(x), atol=1e-12)
