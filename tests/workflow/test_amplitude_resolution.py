"""A wrinkled run reports how finely its mesh resolves the wrinkles and the amplitude
error that implies (fvkfem.workflow.analyse._amplitude_resolution). Reference: the mesh
the run asked for, the quickstart ring's 10 elements per design wavelength times the
refinement (0.4 here: 4; the mesh is finer where the contact line's band grades into the
ring, so n lies between that and the unrefined ring's 10), and the law of
fvkfem.analysis.resolution at the measured n."""

import pytest

from fvkfem.analysis.resolution import amplitude_error


def test_the_summary_says_elements_per_wavelength_and_the_amplitude_error(
        quickstart_from500):
    s = quickstart_from500[0]
    w = s["wrinkles"]
    n = w["elements_per_wavelength"]
    assert 0.8 * 4.0 <= n < 10.0, n
    est = w["amplitude_error_estimate"]
    assert est["relative"] == pytest.approx(amplitude_error("morley", n)["relative"])
    assert not est["inside_measured_range"]          # n ~ 4 < 12: outside the fit
    assert any("wrinkle amplitude: about" in d and "outside the n" in d
               for d in s["diagnostics"]), s["diagnostics"]
    assert s["drops"][0]["wrinkles"]["elements_per_wavelength"] == n
