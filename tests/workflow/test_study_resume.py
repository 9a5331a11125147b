"""An interrupted study run is resumed from its checkpoints by the next call under the same
key, not recomputed (fvkfem.studies.runs, ``partial.json``): so a validation case longer
than one process's life is computed in parts by the same code, and its provenance says so.

Scene: the taut Lame annulus of test_study_cache (stability off, the cheapest 2D run),
loaded by a pressure ramp of a few continuation steps. The run is interrupted (KeyboardInterrupt from
the checkpoint writer, as Ctrl-C would) after its second checkpoint. Reference: the same
case run without interruption (same steps and energies, as in tests/workflow/test_resume.py
for `fvkfem run --resume`).
"""

import json

import pytest
import yaml

from fvkfem.errors import Interrupted
from fvkfem.studies import runs
from fvkfem.studies import sector as ss
from fvkfem.workflow.checkpoints import Checkpoints

GROUPS = ss.AnnulusGroups(1e-3, 1.5, 1e2, R_out=3.0)


def _text(stop: float = 2.0) -> str:
    c = GROUPS.case("taut_path", sector="none", refinement=0.5, stability=False)
    c["continuation"] = {"parameter": "pressure", "start": 0.0, "stop": stop,
                         "spacing": "linear", "initial_steps": 5}
    return yaml.safe_dump(c, sort_keys=False)


def _interrupted(folder, text, after: int = 2):
    saves = {"n": 0}
    original = Checkpoints.save

    def save_then_interrupt(self, *a, **kw):
        original(self, *a, **kw)
        saves["n"] += 1
        if saves["n"] == after:
            raise KeyboardInterrupt

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(Checkpoints, "save", save_then_interrupt)
        with pytest.raises(Interrupted):
            runs.run_folder(text, folder)


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    """The reference: the case run without interruption."""
    return runs.run_folder(_text(), tmp_path_factory.mktemp("full") / "full")


def test_interrupted_run_is_resumed_not_recomputed(tmp_path, full):
    text = _text()
    assert full["status"] == "ok" and len(full["path"]) >= 4
    folder = tmp_path / "parts"
    _interrupted(folder, text)
    part = json.loads((folder / runs.PARTIAL).read_text())
    assert part["parts"] == 1 and part["key"] == full["provenance"]["key"]
    res = runs.run_folder(text, folder)
    assert res["status"] == "ok" and res["resumed"]["from_step"] == 1
    assert len(res["path"]) == len(full["path"])
    for a, b in zip(full["path"], res["path"]):
        assert b["energy"] == pytest.approx(a["energy"], rel=1e-10)
    prov = res["provenance"]
    assert prov["parts"] == 2 and prov["first_started"] == part["started"]
    assert not (folder / runs.PARTIAL).exists()
    # finished: the next call reuses it from the cache
    again = runs.run_folder(text, folder)
    assert again["provenance"]["reused"] is True


def test_fresh_or_another_key_starts_again(tmp_path):
    text = _text()
    folder = tmp_path / "parts"
    _interrupted(folder, text)
    res = runs.run_folder(text, folder, fresh=True)
    assert res["status"] == "ok" and "resumed" not in res
    assert "parts" not in res["provenance"]
    # an interrupted run of another case text in the folder is not resumed
    folder = tmp_path / "other"
    _interrupted(folder, text)
    other = runs.run_folder(_text(stop=1.5), folder)
    assert other["status"] == "ok" and "resumed" not in other
    assert "parts" not in other["provenance"]


def test_report_says_which_runs_were_resumed():
    from fvkfem.validation.runner import case_provenance, provenance_text

    recs = [{"reused": False, "wall_s": 10.0},
            {"reused": False, "wall_s": 20.0, "parts": 3, "first_started": "2026-12-18T01:00"}]
    p = case_provenance(recs)
    assert p["resumed"] == 1
    text = provenance_text(p)
    assert text.startswith("computed on this run (2 runs)")
    assert "1 of them resumed" in text and "2026-12-18T01:00" in text
    assert "resumed" not in provenance_text(case_provenance(recs[:1]))


def test_checkpoints_the_pipeline_refuses_are_run_again_not_cached_as_failed(tmp_path, full):
    """An interrupted run under the key of the case it is asked for, but whose checkpoints
    are another case's (the pipeline's CheckpointMismatch), is run from the start: the
    refusal is not the run's result."""
    text, other = _text(), _text(stop=1.5)
    folder = tmp_path / "foreign"
    _interrupted(folder, other)                  # checkpoints of `other`
    part = json.loads((folder / runs.PARTIAL).read_text())
    part["key"] = runs.run_key(text, {})         # ... filed under `text`'s key
    (folder / runs.PARTIAL).write_text(json.dumps(part))
    res = runs.run_folder(text, folder)
    assert res["status"] == "ok" and "resumed" not in res
    assert "parts" not in res["provenance"]
    assert any("checkpoints were refused" in d for d in res["diagnostics"])
    assert [st["energy"] for st in res["path"]] == pytest.approx(
        [st["energy"] for st in full["path"]], rel=1e-10)
    assert runs.run_folder(text, folder)["provenance"]["reused"] is True
