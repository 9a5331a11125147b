"""The registered validation cases.

Each case is a folder ``validation/<name>/`` holding ``requirement.yaml`` with keys
``requirement`` (one sentence), ``source`` (literature or closed form), ``check``
(``module:function`` producing the measurement), ``quick`` (bool: part of
``fvkfem validate --quick``) and optional ``params``; it may also hold a case file and
small reference data. A test fails when a folder exists that is not listed here or a
listed case has no folder (tests/validation/test_registry.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from fvkfem.errors import InputError

#: every validation case, in report order
REGISTERED: tuple[str, ...] = (
    "theory_constants",
    "theory_approximant",
    "theory_finite_size_roundtrip",
    "axisym_fvk_leading_order_limit",
    "drop_onset_fourier",
    "fem_clamped_plate",
    "fem_taut_drop_vs_1d",
    "fem_lame_annulus",
    "mesh_tolerance_calibration",
    "scene_economy",
    "extreme_matrix",
    "wrinkles_quick",
    "wrinkles_taut_stable",
    "wrinkles_drop_sectors",
    "wrinkles_annulus_tft",
    "wrinkles_gamma_correction",
    "wrinkles_refinement",
    "tft_centred_drop",
    "tft_lame_annulus",
    "tft_convergence",
    "drops_two_tft",
    "drops_interaction",
)

VALIDATION_DIR = Path(__file__).resolve().parents[2] / "validation"


@dataclass(frozen=True)
class ValidationCase:
    name: str
    folder: Path
    requirement: str
    source: str
    check: str
    quick: bool
    params: dict[str, Any] = field(default_factory=dict)


def load_case(name: str, root: Path = VALIDATION_DIR) -> ValidationCase:
    """Read ``root/name/requirement.yaml``; InputError names the missing key."""
    folder = root / name
    path = folder / "requirement.yaml"
    if not path.is_file():
        raise InputError(f"validation case '{name}': {path} is missing", path=str(path))
    data = yaml.safe_load(path.read_text()) or {}
    for key in ("requirement", "source", "check"):
        if not isinstance(data.get(key), str) or not data[key].strip():
            raise InputError(f"{path}: key '{key}' must be a non-empty string",
                             path=key, value=data.get(key), allowed="non-empty string")
    unknown = set(data) - {"requirement", "source", "check", "quick", "params"}
    if unknown:
        raise InputError(f"{path}: unknown keys {sorted(unknown)}", path=str(sorted(unknown)))
    return ValidationCase(name, folder, data["requirement"].strip(), data["source"].strip(),
                          data["check"], bool(data.get("quick", True)),
                          dict(data.get("params") or {}))


def discovered(root: Path = VALIDATION_DIR) -> list[str]:
    """Folders under ``root`` that look like validation cases."""
    return sorted(p.name for p in root.iterdir()
                  if p.is_dir() and not p.name.startswith((".", "_")))
