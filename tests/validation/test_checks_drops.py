"""The two-drop validation case's pieces (fvkfem.validation.checks_drops).

References: the bendability ε⁻¹ = γR²/B and Y = E t are definitions (design.md), read
back by the package's Scene; the rate fit is checked on data built with a known exponent.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fvkfem.case.loader import parse_case
from fvkfem.case.scene import Scene
from fvkfem.validation import checks_drops as cd
from fvkfem.validation.registry import load_case


@pytest.fixture(scope="module")
def prm():
    return load_case("drops_two_tft").params["scene"]


@pytest.mark.parametrize("eps_inv", [3e2, 1e3, 3e3])
def test_case_has_the_bendability_at_fixed_Y(prm, eps_inv):
    c = cd.two_drop_case(prm, eps_inv, refinement=1.0, name="t")
    sc = Scene.from_case(parse_case(c))           # a valid case: the schema accepts it
    assert sc.bendability == pytest.approx(eps_inv, rel=1e-12)
    Y0 = float(prm["young_modulus"]) * float(prm["thickness"])
    assert c["sheet"]["young_modulus"] * c["sheet"]["thickness"] == pytest.approx(Y0, rel=1e-12)
    xs = sorted(d["center"][0] for d in c["drops"])
    assert xs[1] - xs[0] == pytest.approx(float(prm["separation"]))
    assert c["continuation"]["start"] < eps_inv


def test_the_registered_runs_are_seeded_states_at_the_case_bendabilities(prm):
    case = load_case("drops_two_tft")
    runs = cd.fvk_cases(case)
    assert list(runs) == ["e300", "e1000", "e3000"]
    for name, c in runs.items():
        sc = Scene.from_case(parse_case(c))          # valid: no continuation with the seed
        assert sc.bendability == pytest.approx(float(name[1:]), rel=1e-12)
        assert sc.seeded_start and "continuation" not in c
    path = cd.two_drop_case(prm, 1e3, refinement=1.0, name="t")     # auto: the path
    assert not Scene.from_case(parse_case(path)).seeded_start and "continuation" in path


def test_bendability_must_be_positive(prm):
    with pytest.raises(ValueError, match="bendability"):
        cd.with_bendability(cd.two_drop_case(prm, 1e3, refinement=1.0, name="t"), 0.0)


def _summary(values, windows=6):
    return {"status": "ok", "drops": [
        {"index": k, "wrinkles": {"number": 20},
         "errors": {"vs_tension_field_2d": {"T_I": 0.01, "phi": 0.01,
                                            "L_O_outer_field_windows": windows, **v}}}
        for k, v in enumerate(values)]}


def test_rate_table_recovers_a_known_exponent_and_applies_the_bounds():
    eps = np.array([3e2, 1e3, 3e3])
    per = []
    for e in eps:
        v = {q: 0.3 * (e / 3e2) ** -0.5 for q in cd.QUANTITIES + cd.REPORTED}
        per.append(cd.drop_errors(_summary([v, v])))
    bounds = {q: 0.2 for q in cd.QUANTITIES}
    rows, ok = cd._rate_table(eps, per, (0.2, 1.0), bounds)
    assert ok and len(rows) == 2 * len(cd.QUANTITIES + cd.REPORTED)
    assert all(r["fitted p (|err| ~ eps^p)"] == pytest.approx(0.5, abs=1e-12) for r in rows)
    # the same data fail a tighter bound at the largest eps^-1 (0.3/sqrt(10) = 0.095) ...
    _, ok_tight = cd._rate_table(eps, per, (0.2, 1.0), {q: 0.05 for q in cd.QUANTITIES})
    assert not ok_tight
    # ... and a window that excludes 1/2
    _, ok_window = cd._rate_table(eps, per, (0.6, 1.0), bounds)
    assert not ok_window


def test_reported_rows_are_fitted_but_do_not_judge():
    """The crossing (REPORTED) falling at p = 0.1, outside the window and above every
    bound: fitted and shown (pass None), the case still passes on the judged rows."""
    eps = np.array([3e2, 1e3, 3e3])
    per = []
    for e in eps:
        v = {q: 0.3 * (e / 3e2) ** -0.5 for q in cd.QUANTITIES}
        v.update({q: 0.9 * (e / 3e2) ** -0.1 for q in cd.REPORTED})
        per.append(cd.drop_errors(_summary([v, v])))
    rows, ok = cd._rate_table(eps, per, (0.2, 1.0), {q: 0.2 for q in cd.QUANTITIES})
    assert ok
    rep = [r for r in rows if r["quantity"] in cd.REPORTED]
    assert len(rep) == 2 and all(r["pass"] is None for r in rep)
    assert all(r["fitted p (|err| ~ eps^p)"] == pytest.approx(0.1, abs=1e-12) for r in rep)


def test_outer_field_mean_on_too_few_windows_fails():
    """Good values at every bendability, but at 1e3 drop 1's outer-field mean rests on
    MIN_OUTER_WINDOWS - 1 windows: that row fails, the others pass."""
    eps = np.array([3e2, 1e3, 3e3])
    per = []
    for e in eps:
        v = {q: 0.3 * (e / 3e2) ** -0.5 for q in cd.QUANTITIES + cd.REPORTED}
        s = _summary([v, v])
        if e == 1e3:
            s["drops"][0]["errors"]["vs_tension_field_2d"]["L_O_outer_field_windows"] = \
                cd.MIN_OUTER_WINDOWS - 1
        per.append(cd.drop_errors(s))
    rows, ok = cd._rate_table(eps, per, (0.2, 1.0), {q: 0.2 for q in cd.QUANTITIES})
    assert not ok
    bad = [(r["drop"], r["quantity"]) for r in rows if r["pass"] is False]
    assert bad == [(1, "L_O_outer_field_mean_abs")]


def test_rate_table_fails_on_a_missing_value():
    eps = np.array([3e2, 1e3, 3e3])
    v = {q: 0.1 for q in cd.QUANTITIES + cd.REPORTED}
    w = dict(v, hoop_mean_over_S=None)
    per = [cd.drop_errors(_summary([v, v])), cd.drop_errors(_summary([w, v])),
           cd.drop_errors(_summary([v, v]))]
    rows, ok = cd._rate_table(eps, per, (0.0, 1.0), {q: 1.0 for q in cd.QUANTITIES})
    assert not ok
    bad = [r for r in rows if r["pass"] is False]
    assert [(r["drop"], r["quantity"]) for r in bad] == [(1, "hoop_mean_over_S")]
    assert math.isnan(bad[0]["fitted p (|err| ~ eps^p)"])


def test_check_reports_a_run_without_tension_field_errors_and_does_not_crash(
        tmp_path, monkeypatch):
    """A run that ends ok but whose drops carry no comparison (e.g. no wrinkled zone in the
    tension field): the check fails with its table, and draws what it has."""
    monkeypatch.setenv("FVKFEM_CACHE", str(tmp_path / "cache"))
    good = {q: 0.1 for q in cd.QUANTITIES}
    calls = []

    def fake_run(text, folder, **kw):
        calls.append(folder)
        vals = [good, dict(good, L_I_stress_mean_abs=None)] if len(calls) == 2 else [good, good]
        return {**_summary(vals), "dofs": 10, "wall_time_s": 1.0}

    monkeypatch.setattr(cd, "run_folder", fake_run)
    case = load_case("drops_two_tft")
    res = cd.check_two_drops_tft(case, quick=False, figdir=tmp_path / "fig")
    assert len(calls) == 3 and res.passed is False
    assert "seeded from the tension field" in res.summary
    bad = [r for r in res.measured["rates"] if r["pass"] is False]
    assert any(r["drop"] == 2 and r["quantity"] == "L_I_stress_mean_abs" for r in bad)
    assert all(r["drop"] in (1, 2) for r in res.measured["rows"])
