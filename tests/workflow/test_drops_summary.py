"""Several drops everywhere (issue 17 item 3), reduced for the default suite: the shipped
two-drop case (both drops below the membrane onset, tau_bar_inf = 0.08 < 0.2297) run on a
coarse mesh over a short, low-bendability path (eps^-1 = 20 -> 60, no stability
analysis: ~1-2 min). Its summary has one entry per drop, each measured about its own
centre against its own references -- the isolated-drop theory and the 2D tension field of
the scene, whose per-drop numbers must be those of an independent tension-field run of
the same scene (`model.tension_field: true`) -- and its pictures show every drop.

The wrinkled runs themselves (eps^-1 = 1e3) are the cases' own, with -m slow in
tests/test_cases_run.py (~15 min each at refinement 0.3)."""

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from fvkfem.cli import main
from fvkfem.workflow.analyse import OUTER_FIELD_VALID

CASE = Path(__file__).resolve().parents[2] / "cases" / "two_drops.yaml"


def _case(tmp_path: Path, **model) -> Path:
    data = yaml.safe_load(CASE.read_text())
    data["continuation"] = {"parameter": "bendability", "start": 20.0, "stop": 60.0}
    data["model"].update(stability=False, **model)
    if model.get("tension_field"):
        data.pop("continuation")
    p = tmp_path / f"two_drops_{'tft' if model else 'fvk'}.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("two_drops")
    out = {}
    for name, kw in (("fvk", {}), ("tft", {"tension_field": True})):
        o = tmp / name
        rc = main(["run", str(_case(tmp, **kw)), "--out", str(o), "--quiet",
                   "--refinement", "0.3", "--allow-coarse"])
        s = json.loads((o / "summary.json").read_text())
        assert rc == 0, s.get("reason")
        out[name] = (s, o)
    return out


def test_every_drop_has_its_own_entry_and_references(runs):
    s, _ = runs["fvk"]
    assert len(s["drops"]) == 2
    centres = [d["center"] for d in s["drops"]]
    assert centres == [pytest.approx([-2e-3, 0.0]), pytest.approx([2e-3, 0.0])]
    for d in s["drops"]:
        assert d["T_I"] > 0 and d["T_O"] > 0 and d["phi"] > 0
        ref = d["reference"]
        assert ref["isolated_drop"]["wrinkled"] is True
        assert "tension-field solution of this scene" in ref["zone_source"]
        assert ref["zone"]["L_I"] == pytest.approx(ref["tension_field_2d"]["L_I"])
    # mirror-symmetric scene: the two drops' numbers agree up to the mesh's asymmetry
    # (a drop measured about the wrong centre, or over the other drop's zone, would
    # break it); at eps^-1 = 60 phi is read 8..24 l* ~ 0.5..1.6 R from the contact line
    # (the run says so) and is not the force-balance slope, only positive
    a, b = s["drops"]
    assert a["T_I"] == pytest.approx(b["T_I"], rel=0.02)
    assert a["phi"] == pytest.approx(b["phi"], rel=0.05)
    assert s["T_I"] == a["T_I"]             # the top level is the first drop


def test_tension_field_reference_is_that_of_an_independent_tension_field_run(runs):
    """Second computation: the reference phase's tension field (refinement 0.7 x 0.3,
    at least 0.3) against `model.tension_field: true` on the same scene at refinement
    0.3: the same solver on a mesh of the same refinement, so equal within its mesh
    noise (T_I to 1 %, zone extents to 5 %)."""
    s, _ = runs["fvk"]
    t, out_t = runs["tft"]
    for d, td in zip(s["drops"], t["drops"]):
        ref = d["reference"]["tension_field_2d"]
        assert ref["T_I"] == pytest.approx(td["T_I"], rel=0.01)
        z = td["wrinkled_zone"]
        assert ref["L_I"] == pytest.approx(z["L_I"], rel=0.05)
        assert ref["L_O"] == pytest.approx(z["L_O"], rel=0.05)
    assert (out_t / "tension_field.png").stat().st_size > 0


def test_errors_against_the_tension_field_per_drop(runs):
    """errors.vs_tension_field_2d is the relative difference of the drop's own numbers
    and its tension-field reference; far below the onset (eps^-1 = 60) the sheet is
    nearly axisymmetric about each drop and compressive in the TFT zone, where the
    tension field has no hoop stress: the hoop mean is negative, and a stress-based
    extent is found in most windows."""
    s, out = runs["fvk"]
    for k, d in enumerate(s["drops"]):
        e = d["errors"]["vs_tension_field_2d"]
        ref = d["reference"]["tension_field_2d"]
        assert e["T_I"] == pytest.approx(d["T_I"] / ref["T_I"] - 1.0)
        assert "2D tension-field solution" in e["source"]
        assert e["hoop_mean_over_S"] < 0
        assert e["L_O_stress_windows"] >= 12
        w = d["tension_field_2d"]["windows"]
        assert len(w["angle"]) == 18 and len(w["stress"]["L_O"]) == 18
        # the outer-field reading: valid where the tension field's own reading gives its
        # edge within OUTER_FIELD_VALID (the far side, away from the other drop)
        of = w["outer_field"]
        valid = np.array(of["valid"])
        tf_lo = np.array([np.nan if v is None else v for v in w["tension_field"]["L_O"]])
        tf_read = np.array([np.nan if v is None else v for v in of["all"]["tension_field_L_O"]])
        assert valid.sum() >= 3
        assert np.all(np.abs(tf_read[valid] / tf_lo[valid] - 1) <= OUTER_FIELD_VALID)
        # no taut band between the drops, whose zones join: the two windows facing the
        # other drop (at 0 deg from drop 1, 180 deg from drop 2) have no reading
        ang = np.degrees(np.array(w["angle"]))
        facing = np.abs((ang - (0.0 if k == 0 else 180.0) + 180.0) % 360.0 - 180.0) < 20.0
        assert facing.sum() == 2 and not valid[facing].any()
        assert e["L_O_outer_field_windows"] == sum(
            1 for m, r in zip(of["L_O"], of["tension_field_L_O"]) if m is not None and r)
        assert (out / f"drop_{k + 1}.png").stat().st_size > 0
    for name in ("drops.png", "tension_field_reference.png"):
        assert (out / name).stat().st_size > 0, name
