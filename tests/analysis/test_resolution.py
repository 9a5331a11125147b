"""Elements per wrinkle wavelength of a mesh and the amplitude error that implies
(fvkfem.analysis.resolution). References: a uniform mesh, whose n follows from its edge
length and the area-median radius of the zone, sqrt((L_I² + L_O²)/2); the law's own
formula at its measured points (validation/benchmarks/wrinkle_resolution.md)."""

import math

import numpy as np
import pytest
from skfem import MeshTri

from fvkfem.analysis.resolution import AMPLITUDE_LAW, amplitude_error, elements_per_wavelength


def _uniform(h):
    x = np.arange(-3.0, 3.0 + h / 2, h)
    return MeshTri.init_tensor(x, x)


@pytest.mark.parametrize("h", [0.1, 0.05])
def test_uniform_mesh(h):
    m = _uniform(h)
    h_e = h * (2 + math.sqrt(2)) / 3                  # mean edge of the right triangles
    n = elements_per_wavelength(m.p, m.t, (0.0, 0.0), 1.0, 2.0, 20)
    assert n == pytest.approx(2 * math.pi * math.sqrt(2.5) / 20 / h_e, rel=0.03)


def test_a_fine_band_inside_the_zone_does_not_count_for_it():
    """A band of a tenth of the zone's area meshed 8x finer (a contact line; the
    refinement's closure spreads it somewhat) moves n by less than a quarter, where the
    median by count would follow the band."""
    m = _uniform(0.1)
    coarse = elements_per_wavelength(m.p, m.t, (0.0, 0.0), 1.0, 2.0, 20)
    fine = m
    for _ in range(3):
        r = np.hypot(*fine.p[:, fine.t].mean(axis=1))
        fine = fine.refined(np.nonzero(np.abs(r - 1.5) < 0.047)[0])
    n = elements_per_wavelength(fine.p, fine.t, (0.0, 0.0), 1.0, 2.0, 20)
    assert fine.t.shape[1] > 2 * m.t.shape[1]         # most triangles are in the band
    assert n == pytest.approx(coarse, rel=0.25)
    P = fine.p[:, fine.t]
    c = P.mean(axis=1)
    r = np.hypot(*c)
    sel = (r >= 1.0) & (r <= 2.0)
    h = sum(np.linalg.norm(P[:, i, sel] - P[:, (i + 1) % 3, sel], axis=0) for i in range(3)) / 3
    assert np.median(2 * math.pi * r[sel] / 20 / h) > 2 * coarse    # by count: the band


def test_no_zone_or_no_triangles():
    m = _uniform(0.1)
    assert elements_per_wavelength(m.p, m.t, (0.0, 0.0), 2.0, 1.0, 20) is None
    assert elements_per_wavelength(m.p, m.t, (0.0, 0.0), 1.0, 2.0, None) is None
    assert elements_per_wavelength(m.p, m.t, (10.0, 10.0), 1.0, 2.0, 20) is None


def test_amplitude_error_follows_the_measured_law():
    law = AMPLITUDE_LAW["morley"]
    e = amplitude_error("morley", 24.0)
    assert e["relative"] == pytest.approx(law.e10 * 2.4 ** -law.p)
    assert e["inside_measured_range"] and "wrinkle_resolution.md" in e["source"]
    # measured: +2.98 % at n = 24, +0.95 % at n = 48 against the fitted A(inf)
    assert e["relative"] == pytest.approx(0.0298, abs=0.002)
    assert amplitude_error("morley", 48.0)["relative"] == pytest.approx(0.0095, abs=0.001)
    assert not amplitude_error("morley", 5.0)["inside_measured_range"]
    assert amplitude_error("hhj", 24.0) is None
    assert amplitude_error("morley", None) is None


def test_argyris_law_is_the_full_disc_series():
    """validation/benchmarks/wrinkle_resolution_full_disc.md: against its fitted A(inf),
    Argyris' amplitude was -0.78 % at n = 5.19 and -0.14 % at n = 8.87 (from below)."""
    e = amplitude_error("argyris", 5.19)
    assert e["relative"] == pytest.approx(-0.0078, abs=0.0005)
    assert amplitude_error("argyris", 8.87)["relative"] == pytest.approx(-0.0014, abs=0.0002)
    assert e["inside_measured_range"] and "full_disc" in e["source"]
    assert not amplitude_error("argyris", 30.0)["inside_measured_range"]
