"""Profile, spectrum, convergence and continuation-path plots."""

from __future__ import annotations

import numpy as np
import pytest

from fvkfem.io.plots import (loglog_slope, plot_convergence, plot_path, plot_profiles,
                             plot_spectrum)


def png_ok(path, size):
    from PIL import Image

    assert path.is_file() and path.stat().st_size > 0
    with Image.open(path) as im:
        assert im.format == "PNG" and im.size == tuple(size)
        arr = np.asarray(im.convert("RGB"), dtype=float)
    assert arr.var() > 0


def test_profiles(tmp_path):
    r = np.linspace(0.05, 8.0, 120)
    srr = np.where(r < 1, 1.0, 1.0 / r)
    stt = np.where(r < 1, 1.0, np.where(r < 2.5, 0.0, 0.2 - 1 / r**2))
    out = tmp_path / "stress.png"
    plot_profiles(out, r, {"σ_rr": srr * 1.01, "σ_θθ": stt + 0.01},
                  reference={"TFT σ_rr": (r, srr), "TFT σ_θθ": (r, stt)},
                  xlabel="r / R", ylabel="stress / T*", vlines={"contact line": 1.0, "L_O": 2.5, "L_I": None},
                  size=(640, 480))
    png_ok(out, (640, 480))
    out2 = tmp_path / "amp.png"
    plot_profiles(out2, r, {"A(r)": np.exp(-(r - 1.5) ** 2) * 1e-6}, logy=True,
                  ylabel="amplitude [m]", vlines=[1.0, (2.5, "L_O")], size=(500, 400))
    png_ok(out2, (500, 400))


def test_profiles_nan_named(tmp_path):
    r = np.linspace(0, 1, 10)
    y = r.copy()
    y[3] = np.nan
    out = tmp_path / "p.png"
    with pytest.raises(ValueError, match="sigma_tt"):
        plot_profiles(out, r, {"sigma_rr": r, "sigma_tt": y})
    with pytest.raises(ValueError, match="TFT"):
        plot_profiles(out, r, {"sigma_rr": r}, reference={"TFT": (r, y)})
    assert not out.exists()


def test_spectrum(tmp_path):
    m = np.arange(0, 61)
    p = np.exp(-0.5 * ((m - 20) / 2.0) ** 2) + 1e-8
    p[0] = 5.0
    out = tmp_path / "spec.png"
    plot_spectrum(out, m, p, size=(600, 400))
    png_ok(out, (600, 400))
    p[5] = np.nan
    with pytest.raises(ValueError, match="power"):
        plot_spectrum(out, m, p)


def test_convergence_slope(tmp_path):
    h = np.array([0.4, 0.2, 0.1, 0.05])
    out = tmp_path / "conv.png"
    slopes = plot_convergence(out, h, {"w(0)": 3 * h**2, "T_I": 0.1 * h}, fit=True,
                              xlabel="h / R", expected_slope=2.0, size=(600, 500))
    png_ok(out, (600, 500))
    assert slopes["w(0)"][0] == pytest.approx(2.0)
    assert slopes["w(0)"][1] == pytest.approx(3.0)
    assert slopes["T_I"][0] == pytest.approx(1.0)
    # fit over a sub-range only (the asymptotic regime)
    e = np.where(h > 0.15, 0.5, 3 * h**2)
    s = plot_convergence(out, h, e, fit=(0.04, 0.11), labels="err")
    assert s["err"][0] == pytest.approx(2.0)
    assert loglog_slope(h, h**-0.25)[0] == pytest.approx(-0.25)


def test_path_marks_mode_changes(tmp_path):
    eps = np.geomspace(1e2, 1e4, 9)
    m = np.array([10, 10, 12, 12, 12, 15, 15, 15, 18], float)
    energy = 1.0 / np.sqrt(eps)
    out = tmp_path / "path.png"
    changes = plot_path(out, eps, {"wrinkle number m": m, "energy [J]": energy},
                        logy=["energy [J]"], size=(640, 600))
    png_ok(out, (640, 600))
    assert len(changes) == 3
    assert eps[1] < changes[0] < eps[2] and eps[4] < changes[1] < eps[5] and eps[7] < changes[2] < eps[8]
    with pytest.raises(ValueError, match="energy"):
        plot_path(out, eps, {"m": m, "energy": np.full(9, np.inf)})
