"""A bendability path that slides through the onset without a negative pivot.

On a mesh without the scene's exact symmetry the wrinkling bifurcation is imperfect: the
mesh seeds the critical mode, and Newton on the primary branch can follow the branch that
opens continuously onto the stable wrinkled state. The quickstart drop on a coarse
sector (refinement 0.4) continued from eps^-1 = 500 did: every step was stable by its
inertia, and the run ended "axisymmetric", with no onset, at the wrinkled state's energy
(a silent wrong answer). The path now notices the wrinkles by their amplitude
(fvkfem.numerics.bendability.SLIDE) and reports the onset.

Reference (a second path): the same case continued from eps^-1 = 700, whose onset is
seen by the inertia (two negative pivots, then the branch switch); both paths must end in
the same wrinkled state, N and energy, and the same energy gain. The slide's onset is
bracketed as the inertia's is, to the path's onset resolution (0.02 decades): a slide
accepted over a long step went on with that step (the full-disc quickstart jumped from
the slide at 647.6 to 874 and changed its wrinkle number there).
"""

from __future__ import annotations

import math

import pytest

from fvkfem.numerics.bendability import bendability_path

#: the path's default onset bracket [decades]
RESOLUTION = bendability_path.__kwdefaults__["onset_resolution"]


def _event(s: dict, kind: str) -> dict:
    return next(e for e in s["events"] if e["event"] == kind)


def test_a_path_sliding_onto_wrinkles_reports_the_onset(tmp_path, coarse_quickstart,
                                                        quickstart_from500):
    slid = quickstart_from500[0]
    ref = coarse_quickstart(tmp_path, "from700", 700.0)
    assert slid["status"] == ref["status"] == "ok"
    on, on_ref = _event(slid, "onset"), _event(ref, "onset")
    assert on_ref["n_negative"] >= 1 and "detected" not in on_ref     # seen by the inertia
    # not by a pivot: by the amplitude, or (once the slid steps are rejected and halved)
    # by the primary branch's Newton failing near the imperfect bifurcation
    assert "wrinkle amplitude" in on["detected"] or "Newton failing" in on["detected"]
    lo, hi = on["bracket_eps_inv"]
    assert lo < hi <= on_ref["eps_inv"] * 1.05
    assert math.log10(hi / lo) <= RESOLUTION * (1 + 1e-9), (lo, hi)
    assert on["critical_m"] == on_ref["critical_m"]
    # the same wrinkled end state by both paths
    assert slid["path"][-1]["branch"] == ref["path"][-1]["branch"] == "wrinkled"
    assert slid["wrinkles"]["number"] == ref["wrinkles"]["number"]
    assert slid["path"][-1]["energy"] == pytest.approx(ref["path"][-1]["energy"], rel=1e-9)
    g, g_ref = _event(slid, "energy gain"), _event(ref, "energy gain")
    assert g["energy_wrinkled"] - g["energy_axisymmetric"] == pytest.approx(
        g_ref["energy_wrinkled"] - g_ref["energy_axisymmetric"], rel=1e-6)
    assert g["energy_wrinkled"] < g["energy_axisymmetric"]
