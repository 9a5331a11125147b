"""The two-scene NGSolve anchor (issue 15): time to target, the NGSolve drop model against
the 1D reference, and a smoke run of ``anchor_run`` on tiny levels."""

import json
import math

import numpy as np
import pytest

from fvkfem.bench import anchor, anchor_run, ngsolve_drop, ngsolve_fvk, scenes

HAVE_NGSOLVE, NGSOLVE_INFO = ngsolve_fvk.available()
needs_ngsolve = pytest.mark.skipif(
    not HAVE_NGSOLVE, reason=f"ngsolve is not importable ({NGSOLVE_INFO}); it is in the "
                             "'bench' extra: pip install 'fvkfem[bench]'")


def _runs(ts, es):
    return [{"time_s": {"total": t}, "error": e} for t, e in zip(ts, es)]


def test_time_to_target_interpolates_a_power_law_exactly():
    """On e = C t^-p (a straight line in log-log) the interpolation is exact: closed form
    t* = (C / target)^(1/p)."""
    C, p = 3e-2, 1.7
    ts = [1.0, 4.0, 30.0, 200.0]
    got = anchor.time_to_target(_runs(ts, [C * t ** -p for t in ts]), 1e-4)
    assert got["how"] == "interpolated"
    assert got["time_s"] == pytest.approx((C / 1e-4) ** (1 / p), rel=1e-12)
    assert got["levels"] == [1, 2]          # t* = 300^(1/1.7) = 28.6 lies in (4, 30)


def test_time_to_target_counts_only_staying_below():
    """A coarse level below the target followed by a finer one above it (a sign change of
    the error) does not count: the bracket is the last level above and the next one."""
    got = anchor.time_to_target(_runs([5.0, 8.0, 40.0], [5e-5, 1.5e-4, 2e-5]), 1e-4)
    assert got["levels"] == [1, 2] and 8.0 < got["time_s"] < 40.0


def test_time_to_target_bounds_and_not_reached():
    assert anchor.time_to_target(_runs([2.0, 5.0], [5e-5, 1e-5]), 1e-4)["time_s"] == 2.0
    nr = anchor.time_to_target(_runs([2.0, 5.0], [5e-3, 1e-3]), 1e-4)
    assert nr["time_s"] is None and "not reached" in nr["how"]


def test_clamped_drop_reference_reproduces_the_issue():
    """Issue 15 quotes the 1D reference w(0) = -7.17911e-5 m (R = 1 mm); the 1D solver
    (``theory.axisym_fvk``, rtol 1e-10) must give it to its 6 digits."""
    ref = scenes.clamped_drop_reference()
    assert ref["converged"]
    assert ref["w0_m"] == pytest.approx(-7.17911e-5, abs=0.6e-10)


@pytest.mark.slow
@needs_ngsolve
def test_ngsolve_drop_coarse_level_matches_1d_reference():
    """One coarse level (h = 0.16 on the contact circle, ~30 k condensed DOFs): w(0) within
    1e-3 and T_I within 1e-3 of the 1D reference. Bound: an order of magnitude above the
    anchor's 1e-4 target, so a level this coarse can start the benchmark's bracket; a
    wrong load (a sign, the missing line force: w(0) off by O(1)) or a missing pre-tension
    (T_I changes by O(T_pre / T_I) ~ 0.8) exceeds it by far. Slow: ~1-3 min on the shared machine (coarser levels do not converge from
    one load step: h = 0.4 diverged in 30 Newton iterations)."""
    ref = scenes.clamped_drop_reference()
    r = ngsolve_drop.solve_in_subprocess(0.16)
    assert r["converged"]
    assert abs(r["w0"] / ref["w0"] - 1) < 1e-3
    assert abs(r["T_I"] / ref["T_I"] - 1) < 1e-3


@pytest.mark.slow
@needs_ngsolve
def test_ngsolve_drop_converges_to_1d_reference():
    """|w(0) error| of the NGSolve drop model over h = 0.16, 0.12, 0.08 on the contact
    circle and the outer edge, every other size scaling with h (``bands=False``: the probe
    rings would hold the mesh next to the contact line at a fixed size, and the error was
    then not monotone). It falls at every level, the fitted rate of log |e| on log h lies
    in [2, 5] (HHJ order 2 with cubic w: h^3 expected for w) and the finest error is below
    2e-4 (2x the anchor's target). Measured when written: -1.09e-3, -4.6e-4, +1.2e-4 (the
    sign changes between the last two, so the last step's rate is on the high side).
    Slow (~5 min on the shared machine)."""
    ref = scenes.clamped_drop_reference()
    hs = (0.16, 0.12, 0.08)
    errs = []
    for h in hs:
        r = ngsolve_drop.solve_in_subprocess(h, bands=False)
        assert r["converged"], h
        errs.append(abs(r["w0"] / ref["w0"] - 1))
    assert all(b < a for a, b in zip(errs, errs[1:])), errs
    rate = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 2.0 <= rate <= 5.0, (rate, errs)
    assert errs[-1] < 2e-4, errs


def test_anchor_smoke_tiny_levels(tmp_path):
    """``anchor_run.study`` on tiny levels (``anchor_run.QUICK``: Argyris on the plate,
    Morley on the drop; target 1e-2 so that the tiny levels bracket it): on both scenes the
    fvkfem errors fall with refinement, the report has the ratio row of both scenes and the
    picture. With NGSolve the plate's ratio is a number; the NGSolve drop needs h <= 0.16
    to converge from one load step (~1 min a level: the slow tests above), so it has no
    levels here and its ratio is None. Two levels a side (the first two of ``QUICK``)."""
    q = dict(anchor_run.QUICK, ngsolve_drop_h=())
    q["plate_h"] = {"argyris": q["plate_h"]["argyris"][:2]}
    q["drop_levels"] = {"morley": q["drop_levels"]["morley"][:2]}
    q["ngsolve_plate_h"] = q["ngsolve_plate_h"][:2]
    data = anchor_run.study(log=lambda m: None, target=1e-2, elements_=("argyris", "morley"),
                            ngsolve=HAVE_NGSOLVE, **q)
    for name, el in (("plate", "argyris"), ("drop", "morley")):
        runs = [r for r in data["scenes"][name]["fvkfem"]["per_element"][el]["runs"]
                if "failed" not in r and "skipped" not in r]
        assert len(runs) >= 2, (name, runs)
        errs = [r["error"] for r in runs]
        assert all(b < a for a, b in zip(errs, errs[1:])), (name, errs)
        assert all(math.isfinite(r["time_s"]["total"]) for r in runs)
    paths = anchor_run.write_report(data, tmp_path / "anchor.json", "smoke")
    md = (tmp_path / "anchor.md").read_text()
    assert all(p.exists() for p in paths)
    for name in ("plate", "drop"):
        row = [ln for ln in md.splitlines() if ln.startswith(f"| {name} |")]
        assert len(row) == 1, md
    if HAVE_NGSOLVE:
        ratio = data["scenes"]["plate"]["ratio"]
        assert ratio["ratio"] is not None and ratio["ratio"] > 0, ratio
        assert data["scenes"]["drop"]["ratio"]["ratio"] is None
    assert "load average" in md and "Reproduce: `smoke`" in md
    assert json.loads((tmp_path / "anchor.json").read_text())["benchmark"] == "anchor"
