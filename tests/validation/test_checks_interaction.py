"""The interaction validation case's pieces (fvkfem.validation.checks_interaction).

References: the case builder is checked against the definitions it must keep (drop
places, ε⁻¹ = γR²/B, Y = E t, read back by the package's Scene) and the far-field rise
against fvkfem.studies.drops.background_rise on the centred drop; the judges are fed
summaries built by hand whose deviations are known, and must fail each criterion when the
data break it.
"""

from __future__ import annotations

import math

import pytest

from fvkfem.case.loader import parse_case
from fvkfem.case.scene import Scene
from fvkfem.errors import InputError
from fvkfem.studies.drops import InteractionRow, InteractionTable, background_rise
from fvkfem.validation import checks_interaction as ci
from fvkfem.validation.registry import load_case

BOUNDS = {"far_T_I": 0.01, "far_extent": 0.05, "near_L_O": 0.10, "tft_far": 0.015}


@pytest.fixture(scope="module")
def case():
    return load_case("drops_interaction")


def test_cases_place_the_drops_and_raise_the_lone_drops_pretension(case):
    prm = case.params["scene"]
    R = float(prm["drop_radius"])
    cs = ci.separation_cases(prm, 300.0, [4.0, 8.0], refinement=1.0, loaded_at=8.0)
    assert set(cs) == {"pair_d4", "alone_d4", "pair_d8", "alone_d8", "alone_loaded_d8"}
    for d in (4.0, 8.0):
        pair, alone = cs[f"pair_d{d:g}"], cs[f"alone_d{d:g}"]
        assert [c["center"][0] for c in pair["drops"]] == pytest.approx([-d * R / 2, d * R / 2])
        assert [c["center"] for c in alone["drops"]] == [pytest.approx([d * R / 2, 0.0])]
        for c in (pair, alone):
            assert Scene.from_case(parse_case(c)).bendability == pytest.approx(300.0, rel=1e-12)
    loaded, plain = cs["alone_loaded_d8"], cs["alone_d8"]
    centred = dict(plain, drops=[dict(plain["drops"][0], center=[0.0, 0.0])])
    rise = background_rise(Scene.from_case(parse_case(centred)))
    assert rise > 0
    assert (loaded["boundary"]["outer"]["pretension"]
            == pytest.approx(plain["boundary"]["outer"]["pretension"] + rise, rel=1e-12))
    with pytest.raises(ValueError, match="overlap"):
        ci.separation_cases(prm, 300.0, [2.0], refinement=1.0)


def _run(drops, status="ok"):
    return {"status": status, "drops": [
        {"T_I": t, "wrinkles": {"number": n, "L_I": li, "L_O": lo}} for n, t, li, lo in drops]}


ALONE = (10, 0.245, 0.82e-3, 3.64e-3)


def _pairs(far_N=10, far_dT=0.004, far_dLO=0.036, near_dLO=-0.20):
    n, t, li, lo = ALONE
    near = (12, t * 0.97, li * 0.98, lo * (1 + near_dLO))
    far = (far_N, t * (1 + far_dT), li * 0.97, lo * (1 + far_dLO))
    return ({4.0: _run([near, near]), 8.0: _run([far, far])},
            {4.0: _run([ALONE]), 8.0: _run([ALONE])})


def test_fvk_rows_give_the_deviations_from_the_lone_drop():
    pairs, alone = _pairs()
    rows = ci.fvk_rows(pairs, alone, _run([ALONE]), 8.0)
    assert len(rows) == 4
    far = [r for r in rows if r["d/R"] == 8.0]
    assert all(r["dT_I"] == pytest.approx(0.004) and r["dL_O"] == pytest.approx(0.036)
               and r["dL_I"] == pytest.approx(-0.03) for r in far)
    assert all(r["dT_I loaded"] == pytest.approx(0.004) for r in far)
    # the same columns in every row (the report's table takes the first row's)
    assert all(list(r) == list(rows[0]) for r in rows)
    assert all(r["dT_I loaded"] is None for r in rows if r["d/R"] == 4.0)
    crit, ok = ci.judge_fvk(rows, far=8.0, bounds=BOUNDS)
    assert ok, [c for c in crit if not c["pass"]]


@pytest.mark.parametrize("broken, criterion", [
    ({"far_N": 11}, "N pair = N alone"),
    ({"far_dT": 0.015}, "max |dT_I|"),
    ({"far_dLO": 0.06}, "max |dL_O|"),
    ({"near_dLO": -0.05}, "the zones interact"),
    ({"near_dLO": -0.03, "far_dLO": 0.04}, "max |dL_O| falls"),
])
def test_fvk_judge_fails_each_broken_criterion(broken, criterion):
    pairs, alone = _pairs(**broken)
    crit, ok = ci.judge_fvk(ci.fvk_rows(pairs, alone), far=8.0, bounds=BOUNDS)
    assert not ok
    assert any(criterion in c["criterion"] for c in crit if not c["pass"]), crit


def test_a_failed_or_unwrinkled_run_fails_the_judge():
    pairs, alone = _pairs()
    pairs[8.0] = {"status": "failed", "reason": "Newton did not converge", "drops": []}
    rows = ci.fvk_rows(pairs, alone)
    assert all(math.isnan(r["dT_I"]) for r in rows if r["d/R"] == 8.0)
    assert [r["reason"] for r in rows if r["d/R"] == 8.0] == ["Newton did not converge"] * 2
    assert not ci.judge_fvk(rows, far=8.0, bounds=BOUNDS)[1]
    pairs, alone = _pairs()
    n, t, li, lo = ALONE
    pairs[8.0] = _run([(None, t, None, None)] * 2)          # no wrinkles: no N, no extents
    assert not ci.judge_fvk(ci.fvk_rows(pairs, alone), far=8.0, bounds=BOUNDS)[1]
    # no pair at d >= far at all
    pairs, alone = _pairs()
    del pairs[8.0]
    crit, ok = ci.judge_fvk(ci.fvk_rows(pairs, alone), far=8.0, bounds=BOUNDS)
    assert not ok and any("d >= 8" in c["criterion"] for c in crit)


def _band(band_N, path_N=10, values=None):
    """A run_band result: rows seeded with each N of ``band_N`` that kept it (and one
    that slid away), analysed drop values ``values`` (default: the lone drop's)."""
    n, t, li, lo = ALONE
    v = values or {"T_I": t, "L_I": li, "L_O": lo}
    rows = [{"shift": N - path_N, "seeded N": N, "N": N, "converged": True,
             "energy": -1.0 - 0.01 * N, "drop": {**v, "N": N}} for N in band_N]
    if band_N:
        rows.append({"shift": 5, "seeded N": path_N + 5, "N": path_N, "converged": True,
                     "energy": -1.0, "drop": {**v, "N": path_N}})
    return {"band": sorted(band_N), "preferred": max(band_N, default=None), "rows": rows,
            "wall_s": 1.0, "provenance": {"reused": False}}


@pytest.mark.parametrize("far_N, band_N, ok", [
    (11, [9, 10, 11], True),     # another N than the lone path's, but in its band
    (12, [9, 10, 11], False),    # outside the band
    (10, [11, 12], False),       # the lone drop's own N (10) is not in its band
    (10, [], False),             # no stable end state at all: an empty band fails
])
def test_with_a_band_the_pair_N_must_lie_in_it(far_N, band_N, ok):
    pairs, alone = _pairs(far_N=far_N)
    rows = ci.fvk_rows(pairs, alone, bands={8.0: _band(band_N)})
    assert all(list(r) == list(rows[0]) for r in rows)
    assert all(r["N band alone"] is None for r in rows if r["d/R"] == 4.0)
    crit, passed = ci.judge_fvk(rows, far=8.0, bounds=BOUNDS)
    assert passed is ok, crit
    assert not any("N pair = N alone" in c["criterion"] for c in crit)
    assert any("band of stable N" in c["criterion"] for c in crit)


def test_same_N_deviations_come_from_the_band_state_of_the_pair_N():
    pairs, alone = _pairs(far_N=11)
    n, t, li, lo = ALONE
    band = _band([9, 10, 11], values={"T_I": t * 1.002, "L_I": li, "L_O": lo * 0.9})
    far = [r for r in ci.fvk_rows(pairs, alone, bands={8.0: band}) if r["d/R"] == 8.0]
    assert all(r["dT_I same N"] == pytest.approx(1.004 / 1.002 - 1) for r in far)
    assert all(r["dL_O same N"] == pytest.approx(1.036 / 0.9 - 1) for r in far)
    far = [r for r in ci.fvk_rows(*_pairs(far_N=12), bands={8.0: band}) if r["d/R"] == 8.0]
    assert all(r["dT_I same N"] is None for r in far)      # 12 is not in the band


def _row(d, pair, loaded):
    q = dict(zip(("T_I", "L_I", "L_O"), pair))
    return InteractionRow(d, q["T_I"], q["T_I"], q["L_I"], q["L_O"], 1e-3, 100,
                          alone=dict(zip(("T_I", "L_I", "L_O"), loaded)),
                          alone_loaded=dict(zip(("T_I", "L_I", "L_O"), loaded)))


def test_tension_field_judge_against_the_loaded_lone_drop():
    lone = (0.25, 0.84e-3, 3.3e-3)
    near = (0.245, 0.84e-3, 2.7e-3)                         # dL_O = -18 %
    far = (0.2475, 0.84e-3, 3.33e-3)                        # -1 %, 0, +0.9 %
    table = InteractionTable([_row(4.0, near, lone), _row(8.0, far, lone)], {}, {}, 0.5)
    rows, crit, ok = ci.judge_tension_field(table, far=8.0, bounds=BOUNDS)
    assert ok and rows[1]["dT_I loaded"] == pytest.approx(-0.01)
    bad = InteractionTable([_row(4.0, near, lone), _row(8.0, (0.2450, *far[1:]), lone)],
                           {}, {}, 0.5)                     # -2 % at 8 R
    assert not ci.judge_tension_field(bad, far=8.0, bounds=BOUNDS)[2]
    weak = InteractionTable([_row(4.0, far, lone), _row(8.0, far, lone)], {}, {}, 0.5)
    assert not ci.judge_tension_field(weak, far=8.0, bounds=BOUNDS)[2]


def test_check_runs_every_case_and_fails_on_missing_bounds(case, tmp_path, monkeypatch):
    """The check hands every case to run_folder once and judges what comes back (the
    tension field replaced by a table built by hand)."""
    monkeypatch.setenv("FVKFEM_CACHE", str(tmp_path / "cache"))
    pairs, alone = _pairs()
    served = {"pair_d4": pairs[4.0], "pair_d8": pairs[8.0], "alone_d4": alone[4.0],
              "alone_d8": alone[8.0], "alone_loaded_d8": _run([ALONE])}
    calls = []

    def fake_run(text, folder, **kw):
        calls.append(folder.name)
        return {**served[folder.name], "dofs": 10, "wall_time_s": 1.0, "events": []}

    lone = (0.25, 0.84e-3, 3.3e-3)
    table = InteractionTable([_row(d, lone if d >= 8 else (0.245, 0.84e-3, 2.7e-3), lone)
                              for d in (4.0, 6.0, 8.0, 12.0)], {}, {}, 0.5)
    monkeypatch.setattr(ci, "run_folder", fake_run)
    monkeypatch.setattr(ci, "tension_field_interaction", lambda *a, **k: table)
    bands = []

    def fake_band(folder, shifts):
        bands.append((folder.name, list(shifts)))
        return _band([9, 10, 11])
    monkeypatch.setattr(ci, "run_band", fake_band)
    res = ci.check_drops_interaction(case, quick=False, figdir=tmp_path / "fig")
    assert sorted(calls) == sorted(served) and res.passed, res.measured["criteria"]
    assert res.figures and res.figures[0].stat().st_size > 0
    # the band of the lone drop at d >= far, with the case's shifts, computed once and
    # then reused from its cache file (and said to be reused)
    assert bands == [("alone_d8", list(case.params["band_shifts"]))]
    assert "computed in" in res.summary and res.measured["band"]
    calls.clear()
    res = ci.check_drops_interaction(case, quick=False, figdir=tmp_path / "fig")
    assert len(bands) == 1 and "reused: run" in res.summary
    # the lone run recomputed (another date under the same key): the band is too
    served["alone_d8"] = {**served["alone_d8"], "provenance": {"key": "k", "computed": "t2"}}
    ci.check_drops_interaction(case, quick=False, figdir=tmp_path / "fig")
    assert len(bands) == 2
    # a band that cannot be computed fails the check with its reason, it does not crash
    def no_band(folder, shifts):
        raise InputError("no checkpoint", path="run")
    monkeypatch.setattr(ci, "run_band", no_band)
    served["alone_d8"] = {**served["alone_d8"], "provenance": {"key": "k", "computed": "t3"}}
    res = ci.check_drops_interaction(case, quick=False, figdir=tmp_path / "fig")
    assert not res.passed and "not computed: InputError: no checkpoint" in res.summary
    served["pair_d8"] = _pairs(far_N=12)[0][8.0]
    calls.clear()
    assert not ci.check_drops_interaction(case, quick=False, figdir=tmp_path / "fig").passed
    broken = type(case)(**{**case.__dict__, "params": {**case.params, "bounds": {}}})
    with pytest.raises(ValueError, match="bounds"):
        ci.check_drops_interaction(broken, quick=False, figdir=tmp_path / "fig")
