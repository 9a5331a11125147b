"""The nondimensional groups of a case, read from and written into its SI keys.

One group changes at fixed others (the sheet's stretching modulus Y = E t, its Poisson
ratio and the drop radius R, or the hole radius R_in of an annulus, are kept), as
:meth:`fvkfem.studies.sector.DropGroups.physical` maps groups to SI:

single drop (γ, θ, R on a sheet with outer tension T = T_pre or T_edge)
    ``gamma_tilde`` = γ/Y, ``tau_bar_inf`` = T/(γ² Y sin²θ)^{1/3}, ``bendability`` =
    ε⁻¹ = γR²/B, ``theta`` = θ [deg], ``R_out_over_R`` = R_out/R. Written back as
    γ = γ̃Y, T = τ̄∞(γ²Y sin²θ)^{1/3}, B = γR²/ε⁻¹ (t = (12(1−ν²)B/Y)^{1/2}, E = Y/t),
    R_out = (R_out/R)·R;

annulus (inner edge pulled by T_in, outer by T_out)
    ``bendability`` = T_in R_in²/B, ``tension_ratio`` = T_in/T_out, ``R_out_over_R`` =
    R_out/R_in (T_in and Y kept).

B = E t³/(12(1−ν²)) = Y t²/(12(1−ν²)).
"""

from __future__ import annotations

import copy
import math
from typing import Any, Mapping

from fvkfem.errors import InputError

DROP_GROUPS = ("gamma_tilde", "tau_bar_inf", "bendability", "theta", "R_out_over_R")
ANNULUS_GROUPS = ("bendability", "tension_ratio", "R_out_over_R")
#: every group a sweep may set, with its symbol (for labels)
GROUPS: dict[str, str] = {
    "gamma_tilde": "γ/Y", "tau_bar_inf": "τ̄∞", "bendability": "ε⁻¹", "theta": "θ [deg]",
    "R_out_over_R": "R_out/R", "tension_ratio": "T_in/T_out",
}


def _outer_key(case: Mapping[str, Any]) -> str:
    outer = case["boundary"]["outer"]
    return "pretension" if outer.get("type") == "clamped" else "tension"


def kind(case: Mapping[str, Any]) -> str:
    """'drop' (exactly one drop), 'annulus' (a hole, no drop) or 'other'."""
    drops = case.get("drops") or []
    if len(drops) == 1:
        return "drop"
    if not drops and (case.get("sheet") or {}).get("inner_radius"):
        return "annulus"
    return "other"


def _bending(sheet: Mapping[str, Any]) -> tuple[float, float]:
    """(Y, B) of a sheet: Y = E t, B = E t³/(12(1−ν²))."""
    E, t, nu = float(sheet["young_modulus"]), float(sheet["thickness"]), \
        float(sheet["poisson_ratio"])
    return E * t, E * t**3 / (12.0 * (1.0 - nu**2))


def groups_of(case: Mapping[str, Any]) -> dict[str, float]:
    """The groups of a case dict (SI keys as in the case file)."""
    k = kind(case)
    sheet = case["sheet"]
    Y, B = _bending(sheet)
    T_out = float(case["boundary"]["outer"][_outer_key(case)])
    if k == "drop":
        d = case["drops"][0]
        g, R, th = float(d["surface_tension"]), float(d["radius"]), float(d["contact_angle"])
        s = math.sin(math.radians(th))
        return {"gamma_tilde": g / Y, "tau_bar_inf": T_out / (g * g * Y * s * s) ** (1 / 3),
                "bendability": g * R * R / B, "theta": th,
                "R_out_over_R": float(sheet["radius"]) / R}
    if k == "annulus":
        T_in = float(case["boundary"]["inner"]["tension"])
        R_in = float(sheet["inner_radius"])
        return {"bendability": T_in * R_in**2 / B, "tension_ratio": T_in / T_out,
                "R_out_over_R": float(sheet["radius"]) / R_in}
    return {}


def with_groups(case: Mapping[str, Any], changes: Mapping[str, float], *,
                where: str = "groups") -> dict[str, Any]:
    """A copy of ``case`` with the groups in ``changes`` set, the others kept.

    InputError (naming ``where.<group>``) for a group this kind of case does not have.
    """
    out = copy.deepcopy(dict(case))
    if not changes:
        return out
    k = kind(case)
    allowed = DROP_GROUPS if k == "drop" else ANNULUS_GROUPS if k == "annulus" else ()
    for name, value in changes.items():
        if name not in allowed:
            what = {"drop": "a single-drop case", "annulus": "an annulus (no drop)"}.get(
                k, "this case (neither one drop nor an annulus without drops)")
            raise InputError(f"{where}.{name}: not a group of {what}; allowed: "
                             f"{', '.join(allowed) or 'none'}", path=f"{where}.{name}",
                             value=value, allowed=", ".join(allowed) or "none")
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"{where}.{name}: got {value!r}; allowed: a number > 0",
                             path=f"{where}.{name}", value=value, allowed="> 0")
    grp = {**groups_of(case), **{n: float(v) for n, v in changes.items()}}
    sheet = out["sheet"]
    Y, _ = _bending(sheet)
    okey = _outer_key(case)
    if k == "drop":
        d = out["drops"][0]
        R = float(d["radius"])
        g = grp["gamma_tilde"] * Y
        s = math.sin(math.radians(grp["theta"]))
        d["surface_tension"] = g
        d["contact_angle"] = grp["theta"]
        out["boundary"]["outer"][okey] = grp["tau_bar_inf"] * (g * g * Y * s * s) ** (1 / 3)
        B = g * R * R / grp["bendability"]
        sheet["radius"] = grp["R_out_over_R"] * R
    else:
        T_in = float(out["boundary"]["inner"]["tension"])
        R_in = float(sheet["inner_radius"])
        out["boundary"]["outer"][okey] = T_in / grp["tension_ratio"]
        B = T_in * R_in**2 / grp["bendability"]
        sheet["radius"] = grp["R_out_over_R"] * R_in
    set_bending_modulus(sheet, B)
    return out


def set_bending_modulus(sheet: dict[str, Any], B: float) -> None:
    """Set a sheet's B = E t³/(12(1−ν²)) in place, Y = E t and ν kept:
    t = (12(1−ν²)B/Y)^{1/2}, E = Y/t."""
    Y, _ = _bending(sheet)
    nu = float(sheet["poisson_ratio"])
    t = math.sqrt(12.0 * (1.0 - nu**2) * B / Y)
    sheet["thickness"], sheet["young_modulus"] = t, Y / t
