"""The wrinkling energy gain at the end of a bendability path when Newton cannot reach the
unwrinkled state directly (fvkfem.workflow.solve.energy_gain).

Seen on two drops far past their onset (eps^-1 = 300, onset 102): Newton from the flat
start stalled at |R| ~ 1e-5 after 30 iterations and the whole run ended failed after
28 minutes. The fallback follows the unwrinkled branch in the bending modulus from the
path's last unwrinkled state (its checkpoint, just below the onset). Reference: the direct Newton solve of the same state on the same
mesh (a second method reaching the same equilibrium); where both fail, the run still ends
ok with the wrinkled state analysed and the gain reported as not computed.

Scene: the quickstart drop (eps^-1 = 1e3, continued from 5e2 over the onset near 805) on
a coarse mesh (refinement 0.4, --allow-coarse), continued from eps^-1 = 500, so the path
is short. The path is computed once (the direct run); each failure is made in a copy of
that run resumed from its checkpoints (``fvkfem run --resume``: the path is read back,
only the end of the run, the energy gain included, is computed again).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from fvkfem.errors import ConvergenceError
from fvkfem.numerics.continuation import NaturalPathResult
from fvkfem.pipeline import run
from fvkfem.workflow import solve

START = 5.0e2


def _run(direct: tuple[dict, Path], tmp_path: Path, name: str, monkeypatch,
         fail: int) -> dict:
    """The direct run (its summary and folder) resumed in a copy from its checkpoints;
    ``fail``: what is made to fail inside the end-of-path energy gain (1: the direct
    Newton; 2: also the fallback's march along the unwrinkled branch; 3: the march ends on
    the wrinkled state; 4: the direct Newton, and the first march ends on the wrinkled
    state)."""
    real_eq, real_gain = solve.equilibrium, solve.energy_gain
    real_march = solve.natural_parameter
    inside = {"gain": False, "marches": 0}

    def eq(*a, **k):
        if inside["gain"]:
            inside["gain"] = False
            raise ConvergenceError("forced by the test", iterations=0, residual=1.0)
        return real_eq(*a, **k)

    def march(*a, **k):
        inside["marches"] += 1
        if fail == 3 or (fail == 4 and inside["marches"] == 1):
            # a march that "arrives" at the wrinkled state itself
            return NaturalPathResult(inside["x"].copy(), [{"D": k["target"],
                                                           "iterations": 0}])
        if fail == 2:
            a[0].set_param("load_factor", 0.25)    # as a load-stepped Newton stopped midway
            raise ConvergenceError("forced by the test", iterations=0, residual=1.0)
        return real_march(*a, **k)

    def gain(*a, **k):
        inside["gain"], inside["x"] = True, a[1]
        before = a[0].params
        out = real_gain(*a, **k)
        inside["params"] = (before, a[0].params)     # P's parameters around the gain
        return out

    monkeypatch.setattr(solve, "equilibrium", eq)
    monkeypatch.setattr(solve, "natural_parameter", march)
    monkeypatch.setattr(solve, "energy_gain", gain)
    summary, folder = direct
    shutil.copytree(folder, tmp_path / name)
    s = run(folder.parent / f"{folder.name}.yaml", tmp_path / name, verbose=False,
            allow_coarse=True, resume=True)
    assert s["resumed"]["from_step"] == len(summary["path"]) - 1   # only the end recomputed
    before, after = inside["params"]
    assert after == before          # the gain leaves P as the path's end left it
    return s


@pytest.fixture(scope="module")
def direct_run(quickstart_from500) -> tuple[dict, Path]:
    """The path from START, shared with test_onset_slide (conftest)."""
    assert quickstart_from500[0]["case"]["continuation"]["start"] == START
    return quickstart_from500


@pytest.fixture(scope="module")
def direct(direct_run) -> dict:
    return direct_run[0]


def _gain(s: dict) -> dict:
    return next(e for e in s["events"] if e["event"] == "energy gain")


def test_the_fallback_reaches_the_state_newton_reaches(direct, direct_run, tmp_path,
                                                       monkeypatch):
    s = _run(direct_run, tmp_path, "fallback", monkeypatch, fail=1)
    assert s["status"] == "ok" and direct["status"] == "ok"
    g, g0 = _gain(s), _gain(direct)
    assert g0["energy_axisymmetric"] is not None
    assert g["energy_axisymmetric"] == pytest.approx(g0["energy_axisymmetric"], rel=1e-9)
    assert g["energy_wrinkled"] == g0["energy_wrinkled"]
    assert g["energy_wrinkled"] < g["energy_axisymmetric"]
    log = (tmp_path / "fallback" / "run.log").read_text()
    # the march starts at the path's last unwrinkled step (just below the onset), read
    # back from its checkpoint, not at the path's start, and reports its steps
    last = max(st["eps_inv"] for st in s["path"] if st["branch"] == "axisymmetric")
    assert last > 1.2 * START
    assert f"following the unwrinkled branch from eps^-1 = {last:.4g} (an unwrinkled " \
           "step of the path)" in log
    assert "energy gain: unwrinkled branch at eps^-1 = " in log


def test_a_march_that_ends_wrinkled_is_tried_again_from_the_step_before(
        direct, direct_run, tmp_path, monkeypatch):
    """The march from the last unwrinkled step, just below an imperfect onset, can open
    onto the wrinkled state (seen on this scene once its onset was bracketed to 0.02
    decades: from 683.6; from 666.8 it reached the state Newton reaches): then it is
    tried once more from the unwrinkled step before, and that one's state is the gain's."""
    s = _run(direct_run, tmp_path, "retry", monkeypatch, fail=4)
    g, g0 = _gain(s), _gain(direct)
    assert g["energy_axisymmetric"] == pytest.approx(g0["energy_axisymmetric"], rel=1e-9)
    prims = sorted(st["eps_inv"] for st in s["path"] if st["branch"] == "axisymmetric")
    log = (tmp_path / "retry" / "run.log").read_text()
    assert f"did not reach it; following the unwrinkled branch from eps^-1 = " \
           f"{prims[-2]:.4g} (an unwrinkled step of the path)" in log


def test_when_both_fail_the_run_ends_ok_without_the_gain(direct, direct_run, tmp_path,
                                                        monkeypatch):
    s = _run(direct_run, tmp_path, "nogain", monkeypatch, fail=2)
    assert s["status"] == "ok"
    g = _gain(s)
    assert g["energy_axisymmetric"] is None and "not reached" in g["not_computed"]
    # both marches' reasons (from the last unwrinkled step and from the one before)
    prims = sorted(st["eps_inv"] for st in s["path"] if st["branch"] == "axisymmetric")
    for e in prims[-2:]:
        assert f"the march from eps^-1 = {e:.4g}: forced by the test" in g["not_computed"]
    assert g["energy_wrinkled"] == _gain(direct)["energy_wrinkled"]
    assert any("energy gain of wrinkling not computed" in d for d in s["diagnostics"])
    assert s["wrinkles"]["number"] == direct["wrinkles"]["number"]
    assert s["T_I"] == pytest.approx(direct["T_I"], rel=1e-12)
    # (the march set load_factor 0.25; _run asserts that P's parameters are restored)


def test_a_march_that_ends_wrinkled_is_not_taken_for_the_unwrinkled_state(
        direct, direct_run, tmp_path, monkeypatch):
    """The branch followed from below the onset can open onto the wrinkled state on a mesh
    without the symmetry (as the path itself can): an end state whose wrinkle amplitude
    grew past the path's slide threshold gives no energy gain (ΔE would be ~0), with the
    reason, and the run stands."""
    s = _run(direct_run, tmp_path, "slidmarch", monkeypatch, fail=3)
    assert s["status"] == "ok"
    g = _gain(s)
    assert g["energy_axisymmetric"] is None
    assert g["not_computed"].count("the march ended on a wrinkled state") == 2
    assert s["wrinkles"]["number"] == direct["wrinkles"]["number"]


def test_the_marches_stop_when_their_time_budget_is_spent(direct, direct_run, tmp_path,
                                                          monkeypatch):
    """A budget of 0 s (the path's time × 0, floor 0): the first march stops at its first
    Newton iteration with the budget named, no second march starts, and the run stands
    (seen: two failed marches of ~3,000 s after a 3,800 s path of two drops 4 R apart)."""
    monkeypatch.setattr(solve, "ENERGY_GAIN_BUDGET", 0.0)
    monkeypatch.setattr(solve, "ENERGY_GAIN_MIN_BUDGET", 0.0)
    s = _run(direct_run, tmp_path, "budget", monkeypatch, fail=1)
    assert s["status"] == "ok"
    g = _gain(s)
    assert g["energy_axisymmetric"] is None
    assert g["not_computed"].count("time budget of 0 s") == 1
    log = (tmp_path / "budget" / "run.log").read_text()
    assert log.count("following the unwrinkled branch from eps^-1") == 1   # one march only
    assert g["energy_wrinkled"] == _gain(direct)["energy_wrinkled"]
    assert s["wrinkles"]["number"] == direct["wrinkles"]["number"]


def test_the_budget_follows_the_path_time():
    b = solve.GainBudget.for_path([{"wall_time_s": 1000.0}, {"wall_time_s": 3000.0},
                                   {"wall_time_s": None}])
    assert b.path_seconds == 4000.0
    assert b.seconds == solve.ENERGY_GAIN_BUDGET * 4000.0
    assert solve.GainBudget.for_path([]).seconds == solve.ENERGY_GAIN_MIN_BUDGET
    b.check()                                   # just started: within the budget
