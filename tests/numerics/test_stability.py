"""Eigen-analysis helpers on matrices with known spectra."""

import numpy as np
import pytest
import scipy.sparse as sp

from fvkfem.numerics.stability import analyse_stability, lowest_eigenpairs


def ring_laplacian(n, shift):
    """Periodic 1D Laplacian on n points (eigenvalues 2-2cos(2πm/n): m≠0 double) minus shift."""
    e = np.ones(n)
    L = sp.diags([-e[:-1], 2 * e, -e[:-1]], [-1, 0, 1], format="lil")
    L[0, n - 1] = L[n - 1, 0] = -1
    return sp.csc_matrix(L) - shift * sp.identity(n, format="csc")


def test_double_modes_grouped_and_labelled():
    n = 64
    shift = 2 - 2 * np.cos(2 * np.pi * 1.5 / n)  # makes m = 0, 1 negative
    K = ring_laplacian(n, shift)
    th = 2 * np.pi * np.arange(n) / n

    def classify(v):
        spec = np.abs(np.fft.rfft(v))
        m = int(np.argmax(spec))
        return m, spec[m] ** 2 / (spec**2).sum()

    res = analyse_stability(K, k=7, classify=classify, shift=-1.0)
    ring = 2 - 2 * np.cos(2 * np.pi * np.arange(1, 4) / n)
    expected = np.r_[0.0, np.repeat(ring, 2)] - shift
    np.testing.assert_allclose([md.value for md in res.modes], expected, rtol=1e-8, atol=1e-12)
    mults = res.multiplets
    assert [mp.multiplicity for mp in mults] == [1, 2, 2, 2]
    assert [mp.m for mp in mults] == [0, 1, 2, 3]
    assert not res.stable
    assert res.critical.m == 0


def test_zero_modes_not_mistaken_for_instability():
    n = 50
    K = ring_laplacian(n, 0.0)  # constant vector is an exact zero mode
    res = analyse_stability(K, k=4, shift=-0.1, zero_space=np.ones((n, 1)))
    assert len(res.zero_modes) == 1
    assert res.stable
    assert res.lambda_min == pytest.approx(2 - 2 * np.cos(2 * np.pi / n), rel=1e-8)


def test_generalised_problem_with_mass():
    rng = np.random.default_rng(0)
    d = np.sort(rng.uniform(-1, 5, 40))
    Mdiag = rng.uniform(0.5, 2, 40)
    K, M = sp.diags(d * Mdiag).tocsc(), sp.diags(Mdiag).tocsc()
    vals, _ = lowest_eigenpairs(K, M, k=5, shift=-2.0)
    np.testing.assert_allclose(vals, d[:5], rtol=1e-10)
