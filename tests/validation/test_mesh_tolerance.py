"""The reduced mesh-tolerance validation (validation/mesh_tolerance_calibration): the
default mesh of a tolerance meets it on a small taut scene that no constant was fitted on.

Reference: the 1D full FvK solution of the same case (exact for the axisymmetric branch
of a centred taut drop), through the pipeline's reference phase; the discretisation error
of T_I, T_O and phi is the 2D measurement minus the same measurement of the exact 1D
fields, that of w(0) the 2D value against the 1D one
(fvkfem.validation.checks_mesh.measure).
"""

from __future__ import annotations

import pytest

from fvkfem.validation.checks_mesh import MeshScene, measure

#: a small taut scene (l* = R/110, R_out = 4 R: the analysis' phi windows fit)
SCENE = MeshScene("test_small", gamma_tilde=1e-3, theta_deg=100.0, eps_inv=1000.0,
                  tau_bar=1.2, rho=4.0)


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FVKFEM_MESH_CACHE", str(tmp_path / "meshes"))


@pytest.mark.parametrize("element", ["hhj", "morley"])
def test_default_mesh_meets_a_loose_tolerance(element):
    tol = 1e-2
    row = measure(SCENE, element, tol)
    assert not row["phi_capped"]
    errors = {k: row[f"e_{k}"] for k in ("T_I", "T_O", "w0", "phi")}
    assert all(abs(e) <= tol for e in errors.values()), errors
    # the error is measured, not below the floor: within a factor 100 of the target
    assert max(abs(e) for e in errors.values()) > tol / 100, errors


@pytest.mark.slow      # two runs, ~1 CPU-min
def test_tighter_tolerance_is_more_accurate_and_costs_more():
    loose = measure(SCENE, "hhj", 1e-2)
    tight = measure(SCENE, "hhj", 2e-3)
    assert tight["dofs"] > loose["dofs"]
    assert tight["worst"] <= 2e-3
    assert tight["worst"] < loose["worst"]



#: C3's l*/R (clamped slope, eps^-1 = 300): the contact line's window cap is 2.45 l* there
C3_ELL = 0.0236
C3 = {"C3": {"gamma_tilde": 1e-3, "theta_deg": 120.0, "eps_inv": 300.0, "tau_bar": 0.5}}


def _fake_calibration(monkeypatch, error_of_label):
    """checks_mesh with its FE runs replaced: every quantity of a run labelled L has the
    error ``error_of_label(L)``, l*/R is C3's (the calibration's bookkeeping only)."""
    import fvkfem.validation.checks_mesh as cm

    def fake_measure(s, element, tolerance, *, spec=None, label="base"):
        e = error_of_label(label)
        return {"scene": s.name, "element": element, "tolerance": tolerance, "label": label,
                **{f"e_{k}": e for k in cm.QUANTITIES}, "worst": e}

    monkeypatch.setattr(cm, "measure", fake_measure)
    monkeypatch.setattr(cm, "feature_spec", lambda *a, **k: None)
    monkeypatch.setattr(cm, "_ell_star", lambda s: C3_ELL)
    return cm


def test_refit_lists_but_does_not_fit_sizes_beyond_the_window_cap(monkeypatch):
    """The calibration's bookkeeping (fake errors, no FE run): an h_iso level above the
    sizing's window cap (ContactRule.window_cap, which the default mesh never exceeds) is
    run and listed but not fitted; a level within the cap whose excess exceeds the stated
    constant still fails the fit."""
    import math

    from fvkfem.geometry.accuracy import MODELS, contact_rule

    errors = {"base": 1e-3, "h_iso=3": 0.5, "h_iso=2": None}
    cm = _fake_calibration(monkeypatch, errors.__getitem__)
    ell, tol = C3_ELL, 1e-2                       # C3's l*/R; Morley's calibration tolerance
    # the cap is taken at the largest tolerance the schema allows, not the calibration's
    assert cm.TOLERANCE_MAX == 1e-2
    cap = contact_rule("morley", cm.TOLERANCE_MAX).window_cap(ell, 1.0) / ell
    assert 2.0 < cap < 3.0, cap                   # 2.45 l*: 3 l* is beyond it, 2 l* within
    C = MODELS["morley"].isotropic.C
    params = {"calibration_tolerance": {"morley": tol}, "calibration_scenes": C3,
              "sweeps": {"morley": {"h_iso": [3.0, 2.0]}}}
    for e2, conservative in ((1e-3 + 0.5 * C * 2.0 ** 1.5, True),
                             (1e-3 + 2.0 * C * 2.0 ** 1.5, False)):
        errors["h_iso=2"] = e2
        rows, fits, ok = cm._calibrate(params, quick=False)
        (fit,) = fits
        assert [r["beyond_window_cap"] for r in rows[1:]] == [True, False]
        assert fit["levels used"] == "2" and fit["beyond the window cap (not used)"].startswith("3 ")
        assert math.isclose(fit["C re-fitted"], (e2 - 1e-3) / 2.0 ** 1.5)
        assert ok is conservative and fit["conservative"] is conservative


def test_refit_flags_only_sizes_across_the_line(monkeypatch):
    """Layered sweeps: h0 levels above the window cap are flagged, n_theta levels (sizes
    along the line, which the window does not cap) never are."""
    cm = _fake_calibration(monkeypatch, lambda label: 1e-4)
    params = {"calibration_tolerance": {"hhj": 1e-3}, "calibration_scenes": C3,
              "sweeps": {"hhj": {"n_theta": [8, 96], "h0": [3.0, 2.0]}}}
    rows, fits, ok = cm._calibrate(params, quick=False)
    flags = {r["label"]: r["beyond_window_cap"] for r in rows}
    assert flags == {"base": False, "n_theta=8": False, "n_theta=96": False,
                     "h0=3": True, "h0=2": False}
    assert ok and [f["levels used"] for f in fits] == ["0.785, 0.0654", "2"]
