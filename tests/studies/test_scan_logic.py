"""The bracketing of a sector scan on a known energy curve.

Reference: a closed form. With ΔE(m) = A (ln m − ln N0)² − C the parabola in ln m through
any three samples is the curve itself, so the vertex is N0 exactly, whichever m the walk
samples; the walk must find the interior minimum from any start. The summaries fed to the
scan have the shape of the pipeline's (the end-of-path "energy gain" event, the sector
angle, the scene's units), so the same row extraction as for real runs is exercised.
"""

import math

import pytest
import yaml

from fvkfem.studies.scan import Scan, ScanOptions, chain_m, parabola_vertex

PLAN = {"status": "ok", "eps_end": 1e3, "eps_start": 5e2, "wrinkled": True,
        "critical_m_end": 23, "onset": {"bracket": [690.0, 700.0], "critical_m": 21},
        "m_estimate": 22, "path_followed": True, "evaluations": []}


def _parabola(n: int, n0: float) -> float:
    return 1e-3 * (math.log(n) - math.log(n0)) ** 2 - 1e-4


def _skewed(n: int, n0: float) -> float:
    """Unimodal but not a parabola in ln m: another trio gives another vertex."""
    x = math.log(n) - math.log(n0)
    return 1e-3 * (x * x + 0.8 * x ** 3 if x > -0.6 else 0.1) - 1e-4


def _summary(m: int, n0: float, status: str = "ok", n: int | None = None,
             curve=_parabola) -> dict:
    """A run on the sector 360/m whose state has n wrinkles (default m)."""
    if status != "ok":
        return {"status": status, "reason": "ConvergenceError: synthetic", "scene": {}}
    n = m if n is None else n
    dE_full = curve(n, n0)
    e_ax = 1.0
    return {"status": "ok", "reason": None, "sector_deg": 360.0 / m, "dofs": 1000 * m,
            "wall_time_s": 1.0, "scene": {"Y": 2.0, "length_scale": 1e-3,
                                          "bendability": 1e3},
            "wrinkles": {"number": n, "amplitude": 1e-6 / n, "L_I": 1e-3, "L_O": 2e-3},
            "T_I": 0.3,
            "events": [{"event": "energy gain", "energy_axisymmetric": e_ax,
                        "energy_wrinkled": e_ax + dE_full / m}]}


def _drive(scan: Scan, n0: float, failing=()) -> list[int]:
    """Feed the scan synthetic summaries, one round at a time; the m it asked for."""
    asked = []
    todo = scan.start()
    while todo:
        nxt = []
        for t in todo:
            m = int(t.label.rsplit("/m", 1)[1])
            asked.append(m)
            nxt += scan.feed(t, _summary(m, n0, "failed" if m in failing else "ok"))
        todo = nxt
    return asked


def test_chain_is_strictly_increasing_and_stops_at_3():
    ms = [chain_m(5, 1.25, k) for k in range(-4, 6)]
    got = [m for m in ms if m is not None]
    assert got == sorted(set(got)) and min(got) == 3
    assert chain_m(5, 1.25, -3) is None


def test_parabola_vertex_is_exact_on_a_parabola_in_ln_m():
    n0 = 19.4
    ms = [16, 20, 25]
    dE = [(math.log(m) - math.log(n0)) ** 2 - 1.0 for m in ms]
    assert parabola_vertex(ms, dE) == pytest.approx(n0, rel=1e-10)
    assert parabola_vertex(ms, [-x for x in dE]) is None     # concave: no minimum


@pytest.mark.parametrize("n0,m0,ahead", [(19.4, 22, 1), (19.4, 10, 1), (38.6, 22, 2),
                                         (6.8, 22, 2)])
def test_walk_brackets_the_minimum_from_any_start(tmp_path, n0, m0, ahead):
    scan = Scan({"name": "syn"}, tmp_path, ScanOptions(m0=m0, ahead=ahead, max_points=12),
                plan=PLAN, log=lambda s: None)
    asked = _drive(scan, n0)
    s = scan.summary
    assert s["status"] == "ok" and s["bracketed"] is True
    assert s["preferred_number"] == pytest.approx(n0, rel=1e-9)
    assert abs(s["m_best"] - n0) <= 0.15 * n0
    assert len(asked) == len(set(asked))                     # no sector run twice
    # the path-followed branch (onset m = 21) is a row of its own, not on the chain
    pf = s["path_followed"]
    assert pf["sector_m"] == 21 and pf["number"] == 21
    # the state at N* is the run at round(N*), copied or run for the purpose
    assert s["state"]["m"] == round(n0)
    assert any(r["m"] == round(n0) and "state" in r["roles"] for r in s["scan"])
    assert (tmp_path / "summary.json").is_file() and (tmp_path / "delta_energy.png").is_file()
    # SI energies: the problem unit is Y L^2 and the full sheet is m sectors
    r = next(r for r in s["scan"] if r["m"] == s["m_best"])
    want = 1e-3 * (math.log(r["m"]) - math.log(n0)) ** 2 - 1e-4
    assert r["delta_energy"] == pytest.approx(want * 2.0 * 1e-6, rel=1e-12)


def test_same_answer_serial_and_two_ahead(tmp_path):
    """Walking two points per round (parallel workers) samples more but brackets with the
    same chain neighbours: the same N*."""
    a = Scan({"name": "a"}, tmp_path / "a", ScanOptions(m0=10, ahead=1), plan=PLAN,
             log=lambda s: None)
    b = Scan({"name": "b"}, tmp_path / "b", ScanOptions(m0=10, ahead=2), plan=PLAN,
             log=lambda s: None)
    _drive(a, 23.0)
    _drive(b, 23.0)
    assert a.summary["preferred_number"] == b.summary["preferred_number"]
    assert a.summary["m_best"] == b.summary["m_best"]


def test_unbracketed_within_max_points_and_failed_points(tmp_path):
    scan = Scan({"name": "u"}, tmp_path / "u", ScanOptions(m0=5, max_points=4), plan=PLAN,
                log=lambda s: None)
    _drive(scan, 60.0)
    s = scan.summary
    assert s["bracketed"] is False and s["preferred_number"] is None
    assert "not bracketed" in s["diagnostics"][0]
    # a failed sector is a row with its reason and is left out of the bracket
    scan = Scan({"name": "f"}, tmp_path / "f", ScanOptions(m0=20), plan=PLAN,
                log=lambda s: None)
    _drive(scan, 19.4, failing=(16,))
    s = scan.summary
    bad = next(r for r in s["scan"] if r["m"] == 16)
    assert bad["status"] == "failed" and "synthetic" in bad["reason"]
    assert bad["delta_energy"] is None


def test_stable_scene_has_no_preferred_number(tmp_path):
    plan = {**PLAN, "wrinkled": False, "critical_m_end": None, "eps_start": None}
    scan = Scan({"name": "taut"}, tmp_path, ScanOptions(state=False), plan=plan,
                log=lambda s: None)
    assert scan.start() == [] and scan.done
    assert scan.summary["preferred_number"] is None and scan.summary["status"] == "ok"
    assert scan.summary["reason"] is None and "stable" in scan.summary["diagnostics"][0]
    # with the state asked for, the case runs once on the full sheet
    scan = Scan({"name": "taut"}, tmp_path / "s", ScanOptions(), plan=plan,
                log=lambda s: None)
    (task,) = scan.start()
    assert yaml.safe_load(task.case_text)["discretization"]["sector"] == "none"
    assert scan.feed(task, _summary(1, 5.0)) == [] and scan.done
    assert scan.summary["state"]["m"] == 0 and scan.summary["scan"] == []
    assert scan.summary["T_I"] == 0.3        # the contract keys come from the state


def test_a_sector_that_follows_a_harmonic_samples_that_number(tmp_path):
    """Sectors of m < 12 switch along 2m (their harmonic is unstable first): their runs
    sample ΔE(2m), and the bracket is built from the numbers actually sampled."""
    def harmonic(m, n0):
        return _summary(m, n0, n=2 * m if m < 12 else m)

    scan = Scan({"name": "h"}, tmp_path, ScanOptions(m0=10, max_points=9), plan=PLAN,
                log=lambda s: None)
    todo = scan.start()
    while todo:
        nxt = []
        for t in todo:
            m = int(t.label.rsplit("/m", 1)[1])
            nxt += scan.feed(t, harmonic(m, 19.4))
        todo = nxt
    s = scan.summary
    rows = {r["m"]: r for r in s["scan"]}
    assert rows[10]["sampled_number"] == 20 and rows[10]["number"] == 20
    assert s["bracketed"] and s["preferred_number"] == pytest.approx(19.4, rel=1e-9)


def test_harmonics_below_the_minimum_stop_the_walk(tmp_path):
    def harmonic(m, n0):
        return _summary(m, n0, n=2 * m if m < 20 else m)

    scan = Scan({"name": "b"}, tmp_path, ScanOptions(m0=22, max_points=9), plan=PLAN,
                log=lambda s: None)
    todo = scan.start()
    while todo:
        nxt = []
        for t in todo:
            nxt += scan.feed(t, harmonic(int(t.label.rsplit("/m", 1)[1]), 12.0))
        todo = nxt
    s = scan.summary
    assert s["bracketed"] is False and "harmonic" in s["diagnostics"][0]



def _drive_out_of_order(scan: Scan, n0: float, lagging, numbers=None
                        ) -> tuple[list[int], list[int]]:
    """Like a pool of workers where the runs ``lagging(m)`` are slow: every other
    outstanding run completes first. ``numbers``: m -> the wrinkle number that sector's run
    comes back with (a harmonic), default m. Returns (asked, the m issued while another
    run was still outstanding)."""
    numbers = numbers or {}
    asked, early, pending = [], [], list(scan.start())
    m_of = lambda t: int(t.label.rsplit("/m", 1)[1])      # noqa: E731
    while pending:
        t = next((x for x in pending if not lagging(m_of(x))), pending[0])
        pending.remove(t)
        m = m_of(t)
        asked.append(m)
        new = scan.feed(t, _summary(m, n0, n=numbers.get(m), curve=_skewed))
        if pending and new:
            early += [m_of(x) for x in new]
        pending += new
    return asked, early


def _waiting(tmp_path, name, n0, m0, numbers=None):
    sc = Scan({"name": name}, tmp_path / name, ScanOptions(m0=m0, ahead=2, max_points=12),
              plan=PLAN, log=lambda s: None)
    _drive_out_of_order(sc, n0, lambda m: False, numbers)
    return sc.summary


@pytest.mark.parametrize("n0,m0,lagging", [
    (38.6, 22, lambda m: m == 21),       # upward; the slow run is the path-followed one
    (9.0, 22, lambda m: m >= 22),        # downward; the sectors above the edge lag
])
def test_a_free_slot_runs_the_next_chain_point_early_with_the_same_answer(
        tmp_path, n0, m0, lagging):
    """The minimum beyond the chain's edge: the next chain point starts while a slow run
    still goes on, and the bracketing trio and N* are those of the walk that waits."""
    serial = _waiting(tmp_path, "s", n0, m0)
    par = Scan({"name": "p"}, tmp_path / "p",
               ScanOptions(m0=m0, ahead=2, max_points=12, speculate=2), plan=PLAN,
               log=lambda s: None)
    asked, early = _drive_out_of_order(par, n0, lagging)
    assert early, "no chain point was started early"
    assert par.summary["bracket"]["number"] == serial["bracket"]["number"]
    assert par.summary["preferred_number"] == pytest.approx(serial["preferred_number"],
                                                            rel=1e-12)
    assert len(asked) == len(set(asked))


def test_no_early_upward_point_while_a_lower_sector_may_return_a_harmonic(tmp_path):
    """Upward walk, the lowest chain sector (m = 18) slow and coming back on its harmonic
    36: starting m = 34 early would bracket with 34 instead of 36. Nothing starts early,
    and the trio is that of the walk that waits."""
    numbers = {18: 36}
    serial = _waiting(tmp_path, "s", 29.0, 22, numbers)
    par = Scan({"name": "p"}, tmp_path / "p",
               ScanOptions(m0=22, ahead=2, max_points=12, speculate=2), plan=PLAN,
               log=lambda s: None)
    _, early = _drive_out_of_order(par, 29.0, lambda m: m == 18, numbers)
    assert early == []
    assert par.summary["bracket"]["number"] == serial["bracket"]["number"]


def test_no_early_point_when_the_running_points_can_still_turn_the_walk(tmp_path):
    """Minimum inside the first round (N0 = m0): nothing is known to be at an edge, and
    without free slots (speculate = 0) nothing starts early at all."""
    sc = Scan({"name": "i"}, tmp_path / "i", ScanOptions(m0=22, speculate=2), plan=PLAN,
              log=lambda s: None)
    _, early = _drive_out_of_order(sc, 22.0, lambda m: m == 18)
    assert early == [] and sc.summary["bracketed"]
    sc0 = Scan({"name": "z"}, tmp_path / "z", ScanOptions(m0=22, speculate=0), plan=PLAN,
               log=lambda s: None)
    _, early0 = _drive_out_of_order(sc0, 38.6, lambda m: m == 21)
    assert early0 == []
