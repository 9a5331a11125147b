"""Shared helpers of the case tests: a small valid case and ways to break it."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any, Callable

import yaml

REPO = Path(__file__).resolve().parents[2]
CASES = REPO / "cases"

BASE: dict[str, Any] = {
    "name": "base",
    "sheet": {"radius": 8.0e-3, "inner_radius": None, "thickness": 3.3e-6,
              "young_modulus": 2.2e7, "poisson_ratio": 0.3},
    "drops": [{"radius": 1.0e-3, "center": [0.0, 0.0], "surface_tension": 0.072,
               "contact_angle": 90.0}],
    "boundary": {"outer": {"type": "clamped", "pretension": 0.072}, "slope": "free"},
    "loads": {"pressure": 0.0},
    "discretization": {"element": "morley", "refinement": 1.0, "sector": "none"},
}

ANNULUS: dict[str, Any] = {
    "name": "annulus",
    "sheet": {"radius": 8.0e-3, "inner_radius": 1.0e-3, "thickness": 3.3e-6,
              "young_modulus": 2.2e7, "poisson_ratio": 0.3},
    "boundary": {"outer": {"type": "load", "tension": 1.0e-2},
                 "inner": {"type": "load", "tension": 5.0e-2}},
}

_DELETE = object()


def case_dict(*edits: tuple[str, Any], base: dict | None = None) -> dict:
    """A deep copy of ``base`` (default BASE) with ``("a.b[0].c", value)`` edits.

    The value DELETE removes the key.
    """
    data = copy.deepcopy(BASE if base is None else base)
    for path, value in edits:
        keys: list[Any] = []
        for part in path.split("."):
            if "[" in part:
                name, idx = part[:-1].split("[")
                keys += [name, int(idx)]
            else:
                keys.append(part)
        node = data
        for k in keys[:-1]:
            node = node[k]
        if value is _DELETE:
            del node[keys[-1]]
        else:
            node[keys[-1]] = value
    return data


DELETE = _DELETE


def dump(data: Any) -> str:
    return yaml.safe_dump(data, sort_keys=False)


def write(tmp: Path, content: str | bytes, name: str = "case.yaml") -> Path:
    p = tmp / name
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content, encoding="utf-8")
    return p


Maker = Callable[[], "str | bytes"]
