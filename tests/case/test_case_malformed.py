"""Malformed cases: each raises InputError naming the key path, and through the CLI
(``fvkfem schema --check``) exits with status 2 and no traceback."""

from __future__ import annotations

import subprocess
import sys

import pytest

from _case_base import ANNULUS, DELETE, REPO, case_dict, dump, write
from fvkfem.case.loader import load_case
from fvkfem.case.schema import CaseError
from fvkfem.cli import main
from fvkfem.errors import InputError

Y = 2.2e7 * 3.3e-6  # E t of BASE


def d(*edits, base=None) -> str:
    return dump(case_dict(*edits, base=base))


# (id, file content, text the message must contain: the key path, or a file-level fact)
MALFORMED = [
    # ---- wrong types
    ("thickness-quoted-number", d(("sheet.thickness", "3.3e-6")), "sheet.thickness"),
    ("thickness-with-unit", d(("sheet.thickness", "3.3 um")), "sheet.thickness"),
    ("poisson-bool", d(("sheet.poisson_ratio", True)), "sheet.poisson_ratio"),
    ("pressure-string", d(("loads.pressure", "1 kPa")), "loads.pressure"),
    ("center-scalar", d(("drops[0].center", 0.0)), "drops[0].center"),
    ("center-one-coordinate", d(("drops[0].center", [0.0])), "drops[0].center"),
    ("center-three-coordinates", d(("drops[0].center", [0.0, 0.0, 0.0])),
     "drops[0].center"),
    ("center-string-item", d(("drops[0].center", [0.0, "x"])), "drops[0].center"),
    ("drops-mapping", d(("drops", case_dict()["drops"][0])), "drops"),
    ("drop-not-mapping", d(("drops", [1.0e-3])), "drops[0]"),
    ("sheet-scalar", d(("sheet", 5)), "sheet"),
    ("boundary-outer-scalar", d(("boundary.outer", "clamped")), "boundary.outer"),
    ("stability-yes", "model: {stability: yes}\n" + d(), "model.stability"),
    ("max-steps-float", d(("continuation", {"parameter": "bendability", "start": 100.0,
                                            "max_steps": 10.5})),
     "continuation.max_steps"),
    ("name-number", d(("name", 42)), "name"),
    ("name-spaces", d(("name", "my case")), "name"),
    # ---- ranges
    ("poisson-0.5", d(("sheet.poisson_ratio", 0.5)), "sheet.poisson_ratio"),
    ("poisson-minus-1", d(("sheet.poisson_ratio", -1.0)), "sheet.poisson_ratio"),
    ("angle-180", d(("drops[0].contact_angle", 180.0)), "drops[0].contact_angle"),
    ("angle-0", d(("drops[0].contact_angle", 0.0)), "drops[0].contact_angle"),
    ("drop-radius-negative", d(("drops[0].radius", -1.0e-3)), "drops[0].radius"),
    ("pretension-negative", d(("boundary.outer.pretension", -0.1)),
     "boundary.outer.pretension"),
    ("edge-tension-zero", d(("boundary.outer", {"type": "load", "tension": 0.0})),
     "boundary.outer.tension"),
    ("refinement-zero", d(("discretization.refinement", 0)),
     "discretization.refinement"),
    ("sector-400", d(("discretization.sector", 400)), "discretization.sector"),
    ("exaggeration-negative", d(("output", {"exaggeration": -1.0})),
     "output.exaggeration"),
    ("poisson-nan", d(("sheet.poisson_ratio", float("nan"))), "sheet.poisson_ratio"),
    ("pressure-inf", d(("loads.pressure", float("inf"))), "loads.pressure"),
    # ---- units mix-ups
    ("E-in-MPa", d(("sheet.young_modulus", 22.0)), "MPa/GPa"),
    ("E-absurd", d(("sheet.young_modulus", 2.2e15)), "sheet.young_modulus"),
    ("gamma-in-mN", d(("drops[0].surface_tension", 72.0)), "mN/m"),
    ("thickness-in-um", d(("sheet.thickness", 3.3)), "sheet.thickness"),
    ("radius-in-mm", d(("sheet.radius", 8.0)), "sheet.radius"),
    ("thickness-vs-radius", d(("sheet.thickness", 2.0e-3)), "sheet.thickness"),
    ("pretension-vs-Y", d(("boundary.outer.pretension", 2 * Y)),
     "boundary.outer.pretension"),
    # ---- literals / discriminated union
    ("outer-type-invalid", d(("boundary.outer.type", "fixed")), "boundary.outer.type"),
    ("outer-type-missing", d(("boundary.outer", {"pretension": 0.1})),
     "boundary.outer.type"),
    ("outer-clamped-with-tension", d(("boundary.outer", {"type": "clamped",
                                                         "tension": 0.1})),
     "boundary.outer.tension"),
    ("slope-hinged", d(("boundary.slope", "hinged")), "boundary.slope"),
    ("element-p1", d(("discretization.element", "p1")), "discretization.element"),
    ("outer-polygon-circumscribed", d(("discretization.outer_polygon", "circumscribed")),
     "discretization.outer_polygon"),
    ("continuation-parameter", d(("continuation", {"parameter": "stiffness",
                                                   "start": 1.0})),
     "continuation.parameter"),
    # ---- unknown keys at several depths (with a suggestion)
    ("unknown-top", d(("sheeet", {})), "did you mean 'sheet'"),
    ("unknown-sheet", d(("sheet.thicknes", 1e-6)), "sheet.thicknes"),
    ("unknown-drop", d(("drops[0].radious", 1e-3)), "drops[0].radious"),
    ("unknown-outer", d(("boundary.outer.tensoin", 1.0)), "boundary.outer.tensoin"),
    ("unknown-output", d(("output", {"movie": True})), "output.movie"),
    # ---- missing required keys / sections
    ("missing-name", d(("name", DELETE)), "name"),
    ("missing-sheet", d(("sheet", DELETE)), "sheet"),
    ("missing-boundary", d(("boundary", DELETE)), "boundary"),
    ("missing-outer", d(("boundary.outer", DELETE)), "boundary.outer"),
    ("missing-thickness", d(("sheet.thickness", DELETE)), "sheet.thickness"),
    ("missing-drop-angle", d(("drops[0].contact_angle", DELETE)),
     "drops[0].contact_angle"),
    ("null-sheet", d(("sheet", None)), "sheet"),
    # ---- inconsistent drops / annulus / options
    ("inner-radius-too-big", d(("sheet.inner_radius", 9e-3)), "sheet.inner_radius"),
    ("annulus-without-inner-bc", d(("boundary.inner", DELETE), base=ANNULUS),
     "boundary.inner"),
    ("inner-bc-without-annulus", d(("boundary.inner", {"type": "load",
                                                       "tension": 0.05})),
     "boundary.inner"),
    ("drop-cut-by-edge", d(("drops[0].center", [7.5e-3, 0.0])), "drops[0].center"),
    ("drop-outside-sheet", d(("drops[0].center", [0.0, 2e-2])), "drops[0].center"),
    ("drop-over-hole", d(("drops", [{"radius": 1e-3, "center": [1.5e-3, 0.0],
                                     "surface_tension": 0.072, "contact_angle": 90.0}]),
                         base=ANNULUS), "drops[0].center"),
    ("drops-overlap", d(("drops", [case_dict()["drops"][0],
                                   {"radius": 1e-3, "center": [1.5e-3, 0.0],
                                    "surface_tension": 0.072, "contact_angle": 60.0}])),
     "drops[1].center"),
    ("sector-not-divisor", d(("discretization.sector", 7.0)), "discretization.sector"),
    ("sector-off-centre", d(("drops[0].center", [1e-3, 0.0]),
                            ("discretization.sector", 90)), "discretization.sector"),
    ("sector-argyris", d(("discretization.element", "argyris"),
                         ("discretization.sector", 15.0)), "discretization.sector"),
    ("sector-preferred-hhj", d(("discretization.element", "hhj"),
                               ("discretization.sector", "preferred")),
     "discretization.sector"),
    ("axisymmetric-off-centre", d(("drops[0].center", [1e-3, 0.0]),
                                  ("model", {"axisymmetric": True})),
     "model.axisymmetric"),
    ("seed-bad-value", d(("model", {"initial_state": "tft"})), "model.initial_state"),
    ("seed-without-drops", d(("drops", []), ("loads.pressure", 10.0),
                             ("model", {"initial_state": "tension_field"})),
     "without drops"),
    ("seed-annulus", d(("drops", [{"radius": 1e-3, "center": [4e-3, 0.0],
                                   "surface_tension": 0.072, "contact_angle": 90.0}]),
                       ("model", {"initial_state": "tension_field"}), base=ANNULUS),
     "on an annulus"),
    ("seed-axisymmetric-model", d(("model", {"axisymmetric": True,
                                             "initial_state": "tension_field"})),
     "model.axisymmetric or model.tension_field"),
    ("seed-sector", d(("discretization.sector", "auto"),
                      ("model", {"initial_state": "tension_field"})),
     "full-sheet state"),
    ("seed-hhj", d(("discretization.element", "hhj"),
                   ("model", {"initial_state": "tension_field"})), "saddle-point"),
    ("seed-splu", d(("discretization.linear_solver", "splu"),
                    ("model", {"initial_state": "tension_field"})), "inertia"),
    ("seed-with-continuation", d(("continuation", {"parameter": "bendability",
                                                   "start": 100.0}),
                                 ("model", {"initial_state": "tension_field"})),
     "one state at the case's values"),
    ("h-far-too-big", d(("discretization.h_far", 1.0e-2)), "discretization.h_far"),
    ("continue-pressure-to-zero", d(("continuation", {"parameter": "pressure",
                                                      "start": 1.0})),
     "continuation.stop"),
    ("continue-bendability-from-0", d(("continuation", {"parameter": "bendability",
                                                        "start": 0.0})),
     "continuation.start"),
    ("continue-bendability-plate", d(("drops", []), ("loads.pressure", 10.0),
                                     ("continuation", {"parameter": "bendability",
                                                       "start": 10.0})),
     "continuation.parameter"),
    # ---- YAML-level and file-level problems
    ("yaml-syntax", "name: x\nsheet:\n  radius: [8.0e-3\n  thickness: 1e-6\n", "line "),
    ("yaml-tab-indent", "name: x\nsheet:\n\tradius: 8.0e-3\n", "line 3"),
    ("yaml-duplicate-key", "name: x\nname: y\n", "duplicate key 'name'"),
    ("yaml-two-documents", "name: x\n---\nname: y\n", "line "),
    ("empty-file", "", "empty"),
    ("comments-only", "# nothing here\n\n", "empty"),
    ("binary-junk", bytes(range(256)) * 4, "binary"),
    ("non-utf8", "name: caf\u00e9\n".encode("latin-1"), "UTF-8"),
    ("top-level-list", "- name: x\n- sheet: {}\n", "(top level)"),
    ("top-level-scalar", "just a string\n", "(top level)"),
    ("non-string-key", "1: x\n" + d(), "1"),
]

IDS = [m[0] for m in MALFORMED]


def test_at_least_30_malformed_cases():
    assert len(MALFORMED) >= 30
    assert len(set(IDS)) == len(IDS)


@pytest.mark.parametrize("content,expected", [m[1:] for m in MALFORMED], ids=IDS)
def test_loader_raises_input_error_naming_the_key(tmp_path, content, expected):
    path = write(tmp_path, content)
    with pytest.raises(InputError) as info:
        load_case(path)
    message = str(info.value)
    assert expected in message, message
    if isinstance(info.value, CaseError):  # content errors: the format of each line
        assert str(path) in message
        for p in info.value.problems:
            assert f"{p.path}: got " in message and "; allowed: " in message
        assert info.value.path == info.value.problems[0].path


@pytest.mark.parametrize("content,expected", [m[1:] for m in MALFORMED], ids=IDS)
def test_cli_check_exits_2_without_traceback(tmp_path, capsys, content, expected):
    path = write(tmp_path, content)
    status = main(["schema", "--check", str(path)])
    out, err = capsys.readouterr()
    assert status == 2
    assert expected in err
    assert "Traceback" not in err + out
    assert "ok:" not in out


def test_cli_missing_file(tmp_path, capsys):
    assert main(["schema", "--check", str(tmp_path / "nope.yaml")]) == 2
    assert "not found" in capsys.readouterr().err


def test_cli_directory(tmp_path, capsys):
    assert main(["schema", "--check", str(tmp_path)]) == 2
    assert "not a regular file" in capsys.readouterr().err


def test_missing_file_raises_input_error(tmp_path):
    with pytest.raises(InputError, match="not found"):
        load_case(tmp_path / "missing.yaml")


def test_subprocess_exit_status_and_stderr(tmp_path):
    path = write(tmp_path, d(("drops[0].contact_angle", 190.0)))
    proc = subprocess.run([sys.executable, "-m", "fvkfem", "schema", "--check",
                           str(path)], capture_output=True, text=True, cwd=REPO,
                          timeout=60)
    assert proc.returncode == 2
    assert "drops[0].contact_angle: got 190.0; allowed: number, 0 < contact_angle < " \
           "180 [deg]" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_all_problems_reported_at_once(tmp_path):
    path = write(tmp_path, d(("sheet.thickness", "thin"), ("drops[0].radious", 1.0),
                             ("boundary.slope", "hinged")))
    with pytest.raises(CaseError) as info:
        load_case(path)
    paths = [p.path for p in info.value.problems]
    assert {"sheet.thickness", "drops[0].radious", "boundary.slope"} <= set(paths)
    assert "did you mean 'radius'" in str(info.value)


def test_error_attributes_name_path_value_allowed(tmp_path):
    path = write(tmp_path, d(("sheet.young_modulus", 22.0)))
    with pytest.raises(InputError) as info:
        load_case(path)
    e = info.value
    assert e.path == "sheet.young_modulus"
    assert e.value == 22.0
    assert "1000 <= young_modulus" in e.allowed and "[Pa]" in e.allowed
