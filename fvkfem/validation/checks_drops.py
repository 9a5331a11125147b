"""Validation of several drops: full-sheet FvK wrinkled states against the 2D tension field.

:func:`check_two_drops_tft` (issue 17 item 2, paper §4.2.2): two equal drops on one clamped
sheet, close enough that their wrinkled zones overlap. No axisymmetric theory exists for
this scene; its ε → 0 limit is the 2D tension-field solution of the same scene
(:func:`fvkfem.workflow.tension_field.solve_tension_field_2d`, computed in each run's
reference phase). Each run is a full-sheet FvK state at ε⁻¹ on the mesh designed from
that tension field (:mod:`fvkfem.workflow.tft_mesh`): with ``initial_state: auto`` it is
reached by continuation in bendability from below the onset; with ``tension_field`` it is
the stable state the energy descent reaches from the tension field seeded with wrinkles
(:mod:`fvkfem.workflow.seed`), no path. The summary's
``drops[k].errors.vs_tension_field_2d`` holds, per drop about its own centre:

* ``hoop_mean_over_S``: the area mean of σ_θθ/S over the tension field's wrinkled zone
  (tension-field theory: 0, the compressive hoop stress is relaxed);
* ``L_I_stress_mean_abs``: the mean over 20° windows of the relative difference between
  the FvK zone's inner boundary (where the window's hoop stress turns compressive) and
  the tension field's;
* ``L_O_outer_field_mean_abs``: the same for the outer boundary read from the taut
  field beyond the zone (the per-window Lamé-type fit,
  :func:`fvkfem.analysis.zones.outer_field_extent_windows`), against the same reading
  of the tension field's stresses, over the windows where that reading gives the
  tension field's own edge (``fvkfem.workflow.analyse.OUTER_FIELD_VALID``; at least
  ``MIN_OUTER_WINDOWS`` of them per drop and run).

Each of them must fall with ε = 1/ε⁻¹ like ε^p, p fitted over the bendabilities (≥ 3)
within ``rate_window``, and be below its bound at the largest ε⁻¹. The expected p ≈ 1/2
is the scaling of the residual compression σ_θθ ~ B N²/r² with N ~ ε^{-1/4} (design.md),
and what the Lamé annulus shows (``wrinkles_annulus_tft``: extent error 0.030 → 0.0098
from ε⁻¹ = 1e3 to 1e4).

``REPORTED`` rows are fitted and shown but not judged: ``L_O_stress_mean_abs``, the outer
boundary where the window's hoop stress turns tensile (the "crossing"). It converges
slowly even where the tension field is exact: −0.172 → −0.122 from ε⁻¹ = 1e3 to 1e4 on
the Lamé annulus (p = 0.15, ``wrinkles_annulus_tft``), against −0.030 → −0.0098 for the
outer-field reading; the centred drop's outer-field reading falls with p = 0.34 over
1e3–1e5 (``wrinkles_drop_sectors``). This case judged the crossing until the run of
b691546 failed on it (p = 0.17; validation/benchmarks/drops_two_tft.md says why the
reading changed).

The bendability is set by B at fixed Y = E t (t = (12(1−ν²)B/Y)^{1/2}, E = Y/t), as
:mod:`fvkfem.case.groups` does for one drop.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fvkfem.case.groups import set_bending_modulus
from fvkfem.studies.runs import run_folder
from fvkfem.validation.checks_fem import fit_rate
from fvkfem.validation.checks_wrinkles import _p, _plt, _workdir
from fvkfem.validation.runner import CheckResult, save_figure

__all__ = ["with_bendability", "two_drop_case", "fvk_cases", "drop_errors",
           "check_two_drops_tft"]

#: the per-drop errors against the tension field that must fall with ε (summary keys)
QUANTITIES: tuple[str, ...] = ("hoop_mean_over_S", "L_O_outer_field_mean_abs",
                               "L_I_stress_mean_abs")
#: fitted and shown beside them, not judged (module docstring)
REPORTED: tuple[str, ...] = ("L_O_stress_mean_abs",)
#: the outer-field mean must rest on at least this many windows per drop and run
MIN_OUTER_WINDOWS = 3


def with_bendability(case: dict[str, Any], eps_inv: float) -> dict[str, Any]:
    """A copy of ``case`` at ε⁻¹ = γR²/B of its first drop, Y = E t and ν kept.

    B = γR²/ε⁻¹, t = (12(1−ν²)B/Y)^{1/2}, E = Y/t.
    """
    if not eps_inv > 0:
        raise ValueError(f"bendability must be > 0, got {eps_inv!r}")
    c = copy.deepcopy(case)
    drop = c["drops"][0]
    set_bending_modulus(c["sheet"], float(drop["surface_tension"])
                        * float(drop["radius"]) ** 2 / float(eps_inv))
    return c


def two_drop_case(prm: dict[str, Any], eps_inv: float, *, refinement: float,
                  name: str, initial_state: str = "auto") -> dict[str, Any]:
    """The validation scene at ε⁻¹: two equal drops at (±d/2, 0) on a clamped sheet.

    ``prm`` (the requirement's params): ``young_modulus``, ``thickness`` (their product Y
    is kept), ``poisson_ratio``, ``R_out``, ``drop_radius``, ``surface_tension``,
    ``contact_angle``, ``separation`` (centre to centre), ``pretension``,
    ``continuation_start`` (ε⁻¹ below the onset). ``initial_state``: ``auto`` follows
    the bendability path from ``continuation_start``; ``tension_field`` runs the one
    state at ε⁻¹ seeded from the tension field (:mod:`fvkfem.workflow.seed`), no path.
    """
    R = float(prm["drop_radius"])
    half = 0.5 * float(prm["separation"])
    drop = {"radius": R, "surface_tension": float(prm["surface_tension"]),
            "contact_angle": float(prm["contact_angle"])}
    case = {
        "name": name,
        "sheet": {"radius": float(prm["R_out"]), "inner_radius": None,
                  "thickness": float(prm["thickness"]),
                  "young_modulus": float(prm["young_modulus"]),
                  "poisson_ratio": float(prm["poisson_ratio"])},
        "drops": [{**drop, "center": [-half, 0.0]}, {**drop, "center": [half, 0.0]}],
        "boundary": {"outer": {"type": "clamped", "pretension": float(prm["pretension"])},
                     "slope": "free"},
        "loads": {"pressure": 0.0},
        "discretization": {"element": str(prm.get("element", "morley")),
                           "refinement": float(refinement), "sector": "none"},
        "continuation": {"parameter": "bendability",
                         "start": float(prm["continuation_start"])},
        "model": {"axisymmetric": False, "stability": True},
        "output": {"fields": False, "pictures": False},
    }
    if initial_state != "auto":
        del case["continuation"]
        case["model"]["initial_state"] = initial_state
    return with_bendability(case, eps_inv)


def fvk_cases(case) -> dict[str, dict[str, Any]]:
    """The validation case's FvK runs by name (``e<eps^-1>``; run in the case's folder of
    the validation cache, ``checks_wrinkles._workdir``)."""
    prm = dict(_p(case, "scene", {}))
    eps = sorted(float(e) for e in _p(case, "bendabilities", [3e2, 1e3, 3e3]))
    if len(eps) < 3:
        raise ValueError(f"{getattr(case, 'name', 'two drops')}: a rate needs >= 3 "
                         f"bendabilities, got {eps}")
    refinement = float(_p(case, "refinement", 1.0))
    start = str(_p(case, "initial_state", "auto"))
    return {f"e{e:g}": two_drop_case(prm, e, refinement=refinement, name=f"two_drops_e{e:g}",
                                     initial_state=start) for e in eps}


def _seeded(summary: dict[str, Any], index: Any) -> int | None:
    """The wrinkle number drop ``index`` was seeded with (None: a path, no seed)."""
    seeded = (summary.get("initial_state") or {}).get("seeded_numbers")
    return None if not seeded or index is None else seeded[int(index)]


def drop_errors(summary: dict[str, Any]) -> list[dict[str, Any]]:
    """Per drop of a run's summary: its wrinkle number and errors against the tension field."""
    out = []
    for d in summary.get("drops") or []:
        err = (d.get("errors") or {}).get("vs_tension_field_2d") or {}
        out.append({"index": d.get("index"), "N": (d.get("wrinkles") or {}).get("number"),
                    "T_I err": err.get("T_I"), "phi err": err.get("phi"),
                    "outer-field windows": err.get("L_O_outer_field_windows"),
                    **{q: err.get(q) for q in QUANTITIES + REPORTED}})
    return out


def _rate_table(eps: np.ndarray, per_drop: list[list[dict[str, Any]]],
                window: tuple[float, float], bounds: dict[str, float]
                ) -> tuple[list[dict[str, Any]], bool]:
    """Fitted p of |q| ~ ε^p per drop and quantity, and whether each holds its window and
    its bound at the largest ε⁻¹."""
    rows, ok = [], True
    n_drops = min(len(d) for d in per_drop)
    for k in range(n_drops):
        for q in QUANTITIES + REPORTED:
            vals = np.array([np.nan if d[k][q] is None else abs(float(d[k][q]))
                             for d in per_drop])
            finite = bool(np.all(np.isfinite(vals)) and np.all(vals > 0))
            p = fit_rate(1.0 / eps, vals) if finite else float("nan")
            row = {"drop": k + 1, "quantity": q,
                   **{f"|err| at {e:g}": v for e, v in zip(eps, vals)},
                   "fitted p (|err| ~ eps^p)": p, "window": "reported",
                   "bound at largest eps^-1": None, "pass": None}
            rows.append(row)
            if q in REPORTED:
                continue
            good = bool(finite and window[0] <= p <= window[1] and vals[-1] <= bounds[q])
            if q == "L_O_outer_field_mean_abs":
                good = good and all((d[k].get("outer-field windows") or 0) >= MIN_OUTER_WINDOWS
                                    for d in per_drop)
            ok = ok and good
            row.update({"window": f"[{window[0]:g}, {window[1]:g}]",
                        "bound at largest eps^-1": bounds[q], "pass": good})
    return rows, ok


def check_two_drops_tft(case, quick: bool, figdir: Path) -> CheckResult:
    """Two equal drops: FvK hoop relaxation and zone boundaries → the 2D tension field."""
    prm = dict(_p(case, "scene", {}))
    cases = fvk_cases(case)
    eps = sorted(float(e) for e in _p(case, "bendabilities", [3e2, 1e3, 3e3]))
    start = str(_p(case, "initial_state", "auto"))
    window = tuple(float(x) for x in _p(case, "rate_window", [0.2, 1.0]))
    bounds = {q: float(v) for q, v in _p(case, "bounds", {}).items()}
    missing = [q for q in QUANTITIES if q not in bounds]
    if missing:
        raise ValueError(f"{getattr(case, 'name', 'two drops')}: params.bounds lacks {missing}")
    folder = _workdir(case)
    runs, per_drop, table = [], [], []
    for e in eps:
        s = run_folder(yaml.safe_dump(cases[f"e{e:g}"], sort_keys=False), folder / f"e{e:g}")
        runs.append(s)
        errs = drop_errors(s)
        per_drop.append(errs)
        for d in errs or [{"index": None}]:
            table.append({"eps^-1": e, "status": s.get("status"),
                          "drop": None if d.get("index") is None else int(d["index"]) + 1,
                          "N": d.get("N"), "seeded N": _seeded(s, d.get("index")),
                          "T_I err": d.get("T_I err"),
                          **{q: d.get(q) for q in QUANTITIES + REPORTED},
                          "outer-field windows": d.get("outer-field windows"),
                          "DOFs": s.get("dofs"),
                          "wall s": s.get("wall_time_s"), "reason": s.get("reason")})
    all_ok = all(s.get("status") == "ok" and len(d) == 2 for s, d in zip(runs, per_drop))
    e_arr = np.array(eps)
    if all_ok:
        rates, ok = _rate_table(e_arr, per_drop, window, bounds)  # type: ignore[arg-type]
    else:
        rates, ok = [], False
    figures = []
    if all_ok:
        plt = _plt()
        fig, ax = plt.subplots(figsize=(6, 4.2))

        def absolute(v: Any) -> float:
            return float("nan") if v is None else abs(float(v))

        for k in range(2):
            for q, mk in zip(QUANTITIES + REPORTED, "osd^"):
                ax.loglog(e_arr, [absolute(d[k][q]) for d in per_drop],
                          mk + ("-" if k == 0 else "--"), label=f"drop {k + 1}: |{q}|")
        h0 = absolute(per_drop[0][0]["hoop_mean_over_S"])
        if math.isfinite(h0):
            ax.loglog(e_arr, h0 * (e_arr / e_arr[0]) ** -0.5, "k:", label="∝ ε^{1/2}")
        ax.set_xlabel("bendability ε⁻¹")
        ax.set_ylabel("FvK − tension field (relative)")
        ax.legend(fontsize=7)
        figures.append(save_figure(fig, figdir, "two_drops_tft"))
    p_txt = "; ".join(f"drop {r['drop']} {r['quantity']} p = {r['fitted p (|err| ~ eps^p)']:.2f}"
                      + (" (reported)" if r["pass"] is None else "") for r in rates)
    how = ("stable states seeded from the tension field (model.initial_state: "
           "tension_field, no path)" if start == "tension_field" else
           "bendability paths from below the onset")
    summary = (f"two drops d = {float(prm['separation']) / float(prm['drop_radius']):g} R on a "
               f"clamped sheet, full-sheet FvK at eps^-1 = {', '.join(f'{e:g}' for e in eps)} "
               f"({how}) "
               f"against the 2D tension field: " + (p_txt if rates else
                                                     "not every run ended ok with two drops")
               + f" (window {window}, bounds {bounds} at the largest eps^-1)")
    return CheckResult(ok, summary, tables=[("Two drops: FvK against the tension field", table),
                                            ("Fitted rates", rates)],
                       figures=figures, measured={"rows": table, "rates": rates})
