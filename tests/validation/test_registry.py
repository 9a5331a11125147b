"""The validation registry is complete and every case resolves.

* every folder under validation/ (other than ``figures``, ``benchmarks`` and names
  starting with ``.`` or ``_``) is listed in REGISTERED, and every REGISTERED case has a
  folder with requirement.yaml;
* every requirement.yaml loads (registry.load_case) and its ``check`` resolves to a
  callable;
* smoke test: the runner runs ``theory_constants`` in quick mode and writes a report
  with PASS.
"""

import importlib
import json

import pytest

from fvkfem.validation.registry import REGISTERED, VALIDATION_DIR, load_case
from fvkfem.validation.runner import run_validation

NOT_CASES = {"figures", "benchmarks"}


def _folders():
    return sorted(p.name for p in VALIDATION_DIR.iterdir()
                  if p.is_dir() and p.name not in NOT_CASES
                  and not p.name.startswith((".", "_")))


def test_every_folder_is_registered():
    missing = [name for name in _folders() if name not in REGISTERED]
    assert not missing, f"validation folders not in REGISTERED: {missing}"


def test_every_registered_case_has_a_requirement():
    assert len(set(REGISTERED)) == len(REGISTERED), "duplicate names in REGISTERED"
    lacking = [n for n in REGISTERED if not (VALIDATION_DIR / n / "requirement.yaml").is_file()]
    assert not lacking, f"REGISTERED cases without validation/<name>/requirement.yaml: {lacking}"


@pytest.mark.parametrize("name", REGISTERED)
def test_requirement_loads_and_check_resolves(name):
    case = load_case(name)
    assert case.name == name and case.requirement and case.source
    mod, sep, fn = case.check.partition(":")
    assert sep == ":" and mod and fn, f"{name}: check must be 'module:function', got {case.check!r}"
    func = getattr(importlib.import_module(mod), fn, None)
    assert callable(func), f"{name}: {case.check} does not resolve to a function"
    assert isinstance(case.params, dict)


def test_runner_smoke_theory_constants(tmp_path):
    report = tmp_path / "R.md"
    results = run_validation(quick=True, names=["theory_constants"], report=report,
                             progress=lambda s: None)
    assert [c.name for c, _ in results] == ["theory_constants"]
    text = report.read_text()
    assert "PASS" in text and "FAIL" not in text
    assert "theory_constants" in text
    data = json.loads(report.with_suffix(".json").read_text())
    assert data["theory_constants"]["passed"] is True
