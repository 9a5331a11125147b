"""Loader behaviour on valid input: YAML 1.2 scalars, defaults, immutability."""

from __future__ import annotations

import math

import pytest
from pydantic import ValidationError

from _case_base import BASE, case_dict, dump, write
from fvkfem.case.loader import load_case, load_case_text, parse_case, parse_yaml
from fvkfem.case.schema import Case, CaseError, ClampedOuter, LoadOuter
from fvkfem.errors import InputError

MINIMAL = """\
name: minimal
sheet: {radius: 8e-3, thickness: 1e-7, young_modulus: 1e9, poisson_ratio: 0.3}
drops:
  - {radius: 1e-3, center: [0, 0], surface_tension: 72e-3, contact_angle: 90}
boundary:
  outer: {type: clamped, pretension: 1e-2}
"""


@pytest.mark.parametrize("text,value", [
    ("1e-3", 1e-3), ("1E3", 1e3), ("-2e-5", -2e-5), ("+1.5e+2", 150.0), (".5", 0.5),
    ("3.", 3.0), ("1.0e-7", 1e-7), ("72e-3", 0.072), ("-.inf", -math.inf),
])
def test_yaml12_floats(text, value):
    assert parse_yaml(f"x: {text}\n")["x"] == value
    assert isinstance(parse_yaml(f"x: {text}\n")["x"], float)


@pytest.mark.parametrize("text,value", [
    ("42", 42), ("-7", -7), ("010", 10), ("0o17", 15), ("0x1F", 31),
    ("true", True), ("False", False), ("yes", "yes"), ("no", "no"), ("on", "on"),
    ("off", "off"), ("1:30", "1:30"), ("1_000", "1_000"), ("null", None), ("~", None),
    ('"1e-3"', "1e-3"),
])
def test_yaml12_other_scalars(text, value):
    got = parse_yaml(f"x: {text}\n")["x"]
    assert got == value and type(got) is type(value)


def test_pyyaml_default_would_read_1e_3_as_a_string():
    import yaml
    assert yaml.safe_load("x: 1e-3")["x"] == "1e-3"  # the reason for the YAML 1.2 loader


def test_exponent_without_dot_is_accepted_in_a_case():
    case = load_case_text(MINIMAL, "minimal")
    assert case.sheet.radius == 8e-3 and case.sheet.thickness == 1e-7
    assert case.drops[0].surface_tension == pytest.approx(0.072)
    assert isinstance(case.drops[0].contact_angle, float)  # int accepted as number


def test_quoted_number_is_rejected_not_coerced():
    with pytest.raises(CaseError, match=r"sheet\.thickness: got '1e-7' \(a string\)"):
        load_case_text(MINIMAL.replace("thickness: 1e-7", 'thickness: "1e-7"'))


def test_defaults():
    case = load_case_text(MINIMAL)
    assert case.sheet.inner_radius is None
    assert case.boundary.inner is None and case.boundary.slope == "free"
    assert case.loads.pressure == 0.0
    d = case.discretization
    assert (d.element, d.refinement, d.sector) == ("morley", 1.0, "none")
    assert d.h_contact is d.h_far is d.h_wrinkle is None
    assert case.continuation is None
    assert case.model.axisymmetric is False and case.model.stability is True
    assert case.output.fields and case.output.pictures and case.output.format == "vtu"


def test_discriminated_outer_and_properties():
    c = load_case_text(MINIMAL)
    assert isinstance(c.boundary.outer, ClampedOuter) and c.outer_tension == 1e-2
    c2 = parse_case(case_dict(("boundary.outer", {"type": "load", "tension": 0.5})))
    assert isinstance(c2.boundary.outer, LoadOuter) and c2.outer_tension == 0.5
    assert c.is_axisymmetric and not c.is_annulus


def test_held_plate_pretension_zero_is_valid():
    c = parse_case(case_dict(("drops", []), ("boundary.outer.pretension", 0.0),
                             ("loads.pressure", 10.0)))
    assert c.outer_tension == 0.0


def test_sector_values():
    assert parse_case(case_dict(("discretization.sector", 90))).discretization.sector \
        == 90.0
    assert parse_case(case_dict(("discretization.sector", "auto"))) \
        .discretization.sector == "auto"


def test_case_is_immutable():
    c = parse_case(BASE)
    with pytest.raises(ValidationError):
        c.sheet.thickness = 1.0  # type: ignore[misc]


def test_programmatic_construction_checks_consistency():
    with pytest.raises(InputError):  # CaseError is an InputError
        Case.model_validate(case_dict(("drops[0].center", [7.5e-3, 0.0])))


def test_load_case_from_file_and_bom(tmp_path):
    p = write(tmp_path, "\ufeff" + dump(BASE))
    assert load_case(p).name == "base"
    assert load_case(str(p)).name == "base"


def test_crlf_line_endings(tmp_path):
    p = write(tmp_path, dump(BASE).replace("\n", "\r\n").encode())
    assert load_case(p).sheet.radius == 8e-3


def test_too_large_file(tmp_path):
    p = write(tmp_path, "# " + "x" * 2_000_000 + "\n" + dump(BASE))
    with pytest.raises(InputError, match="too large"):
        load_case(p)


def test_yaml_merge_keys_are_allowed():
    text = MINIMAL.replace(
        "drops:\n  - {radius: 1e-3, center: [0, 0], surface_tension: 72e-3, "
        "contact_angle: 90}\n",
        "drops:\n  - &water {radius: 1e-3, center: [-3e-3, 0], surface_tension: 72e-3,"
        " contact_angle: 90}\n  - {<<: *water, center: [3e-3, 0]}\n")
    case = load_case_text(text)
    assert [d.center for d in case.drops] == [(-3e-3, 0.0), (3e-3, 0.0)]


@pytest.mark.parametrize("text", [
    "a: &a [*a]\n",
    "".join(f"{c}: &{c} [{', '.join(['*' + p] * 10)}]\n"
            for p, c in zip("abcdef", "bcdefg")).replace("b: &b [*a", "a: &a [1]\nb: &b [*a", 1),
])
def test_alias_bombs_are_rejected(text):
    with pytest.raises(InputError, match="expands to more than"):
        load_case_text(text)
