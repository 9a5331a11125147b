"""The band of stable wrinkle numbers at a run's end (fvkfem.studies.band): the rule that
reads the band and the preferred N from the descents' rows, and the refusals."""

import json
from pathlib import Path

import numpy as np
import pytest

from fvkfem.case.loader import load_case_text
from fvkfem.errors import InputError
from fvkfem.workflow.checkpoints import Checkpoints
from fvkfem.studies.band import band_of, last_checkpoint, run_band


def _row(seeded, N, E, converged=True):
    return {"seeded N": seeded, "N": N, "energy": E, "converged": converged}


def test_band_holds_the_numbers_of_the_stable_end_states():
    rows = [_row(9, 9, -1.0), _row(10, 10, -1.2),
            _row(8, 13, -1.25),                 # slid to 13: 13 is stable, 8 is not
            _row(7, 7, -2.0, converged=False),  # not a stable state (and lowest energy)
            _row(12, 12, -1.1)]
    band, preferred = band_of(rows)
    assert band == [9, 10, 12, 13]
    assert preferred == 13


def test_empty_band():
    assert band_of([_row(9, 8, -1.0, converged=False),
                    _row(10, None, None, converged=False)]) == ([], None)


CASE = ("name: taut\nsheet: {radius: 8e-3, thickness: 1e-7, young_modulus: 1e9, "
        "poisson_ratio: 0.3}\ndrops:\n  - {radius: 1e-3, center: [0, 0], "
        "surface_tension: 72e-3, contact_angle: 90}\nboundary:\n  outer: "
        "{type: clamped, pretension: 1e-2}\n")
PATH = CASE + "continuation: {parameter: bendability, start: 10.0}\n"


def _checkpoints(run: Path, states: list[dict]) -> None:
    """Checkpoint files of ``run`` as a run writes them (one per state, x = its index)."""
    case = load_case_text(PATH)
    ck = Checkpoints(run, json.loads(case.model_dump_json()), "bendability")
    ck.follow(lambda st: st, lambda st: (st, {}))
    for k, st in enumerate(states):
        ck.steps.append({"index": k})
        ck.save(np.full(3, k), st, {})


def test_a_run_without_checkpoints_is_refused(tmp_path: Path):
    with pytest.raises(InputError, match="no checkpoint"):
        last_checkpoint(tmp_path, load_case_text(PATH))


def test_last_checkpoint_is_the_last_step(tmp_path: Path):
    _checkpoints(tmp_path, [{"kind": "bendability", "s": 2.0 + 0.01 * k} for k in range(12)]
                 + [{"kind": "bendability", "s": 2.5}])
    x, eps, f, _ = last_checkpoint(tmp_path, load_case_text(PATH))
    assert f.name == "step_0012.npz" and eps == pytest.approx(10**2.5) and x[0] == 12


def test_an_arclength_checkpoint_is_refused(tmp_path: Path):
    _checkpoints(tmp_path, [{"kind": "arclength", "lam": 0.5}])
    with pytest.raises(InputError, match="not a step of a bendability path"):
        last_checkpoint(tmp_path, load_case_text(PATH))


def test_a_case_without_a_bendability_path_is_refused_before_any_computation(tmp_path):
    (tmp_path / "case.yaml").write_text(CASE)
    with pytest.raises(InputError, match="bendability path") as exc:
        run_band(tmp_path, [0, 1])
    assert exc.value.path == "continuation.parameter"


def test_the_analysed_number_labels_a_row():
    rows = [{"seeded N": 10, "N": 10, "energy": -1.0, "converged": True,
             "drop": {"N": 11}}, _row(9, 9, -0.5)]
    assert band_of(rows) == ([9, 11], 11)
