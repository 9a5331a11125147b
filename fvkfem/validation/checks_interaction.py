"""Validation of two equal drops against their separation (issue 17 item 3; paper §4.2.2).

:func:`check_drops_interaction`: two equal drops at (±d/2, 0) on a clamped sheet, and the
same drop alone at (d/2, 0) on the same sheet. A drop far from its neighbour must behave
as if alone; close to it, the wrinkled zones interact. Two computations say so:

* **full-sheet FvK** at one bendability (the wrinkle number needs bending): for each
  separation d a pair run and a lone run (:func:`separation_cases`), each on the mesh
  designed from its own 2D tension field. Per pair drop k the deviations from the lone
  drop, δq = q_pair,k / q_alone − 1, of T_I and of the amplitude extents L_I, L_O
  (``drops[k].wrinkles``), and the wrinkle numbers (:func:`fvk_rows`). At d ≥ ``far``
  (the issue's 8 R) each pair drop's N must lie in the lone drop's band of stable
  wrinkle numbers (``band_shifts``: :func:`fvkfem.studies.band.run_band` from the lone
  run's end state, :func:`lone_band`; the lone drop's own N must lie in it too; without
  ``band_shifts``: equal to the lone drop's N), and δT_I, δL within their bounds;
  from the smallest d to the largest, max_k |δT_I| and max_k |δL_O| must fall; at the
  smallest d the zones must be seen to interact (|δL_O| above a floor), or the check
  would test nothing.
* **the 2D tension field** (ε → 0, :func:`fvkfem.studies.drops.tension_field_interaction`)
  over more separations, against the lone drop whose pretension is raised by the other
  drop's far field ΔA = T∞ − T_pre (:func:`fvkfem.studies.drops.background_rise`; on a
  finite clamped sheet this rise does not fade with d): at d ≥ ``far`` T_I, L_I, L_O
  within a bound, at the smallest d |δL_O| above the floor.

The far-field rise is also run through FvK (one lone run at the raised pretension), and
its δ are reported beside the plain lone drop's, not judged: which lone drop is the
"single-drop value" at finite R_out is what the tension field part decides.

Why a band and not one N: at ε⁻¹ = 3e2 a lone drop holds several wrinkle numbers as
stable states, and a path ends on the one its mode changes left (one drop alone at
(4 R, 0): N = 9; the same drop beside another 8 R away: N = 10;
``validation/benchmarks/drops_interaction.md``). The δ against the lone drop's band state
of the pair drop's own N are reported beside (``dq same N``).

No rate is fitted over d: the deviation changes sign between the near-field interaction
and the far-field rise (tension field: δL_O = −11 % at 4 R, +2.4 % at 6 R, +0.5 % at 8 R
at T_pre = 0.0506 N/m, ``validation/benchmarks/drops_interaction.md``), so it is not a
power of d; the check uses bounds and the fall from the nearest to the farthest pair.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any, Sequence

import yaml

from fvkfem.case.loader import parse_case
from fvkfem.case.scene import Scene
from fvkfem.errors import FvkError
from fvkfem.io.provenance import describe, git_state, run_key, source_hash, utc_now
from fvkfem.io.results import write_json
from fvkfem.studies.band import end_number, run_band
from fvkfem.studies.drops import background_rise, tension_field_interaction
from fvkfem.studies.runs import fresh_requested, run_folder
from fvkfem.validation.checks_drops import two_drop_case
from fvkfem.validation.checks_wrinkles import _p, _plt, _workdir
from fvkfem.validation.runner import CheckResult, save_figure

__all__ = ["separation_cases", "fvk_cases", "lone_band", "fvk_rows", "judge_fvk",
           "judge_tension_field",
           "check_drops_interaction"]

#: the per-drop quantities compared with the lone drop (summary keys under ``drops[k]``)
QUANTITIES: tuple[str, ...] = ("T_I", "L_I", "L_O")


def _label(d: float) -> str:
    return f"{d:g}"


def separation_cases(prm: dict[str, Any], eps_inv: float, separations: Sequence[float], *,
                     refinement: float, loaded_at: float | None = None
                     ) -> dict[str, dict[str, Any]]:
    """Case dicts by name: ``pair_d{d}`` (drops at (±d/2, 0)) and ``alone_d{d}`` (only the
    one at (d/2, 0)) for each d / R in ``separations``; with ``loaded_at`` also
    ``alone_loaded_d{loaded_at}``, the lone drop with the pretension raised by ΔA.

    ``prm`` is the scene of :func:`fvkfem.validation.checks_drops.two_drop_case` without
    ``separation``.
    """
    R = float(prm["drop_radius"])
    out: dict[str, dict[str, Any]] = {}
    for d in separations:
        if not float(d) > 2.0:
            raise ValueError(f"separation d/R = {d!r}: the contact lines overlap (need > 2)")
        pair = two_drop_case({**prm, "separation": float(d) * R}, eps_inv,
                             refinement=refinement, name=f"pair_d{_label(d)}")
        alone = copy.deepcopy(pair)
        alone["drops"] = alone["drops"][1:]
        alone["name"] = f"alone_d{_label(d)}"
        out[pair["name"]], out[alone["name"]] = pair, alone
    if loaded_at is not None:
        base = copy.deepcopy(out[f"alone_d{_label(loaded_at)}"])
        centred = copy.deepcopy(base)
        centred["drops"][0]["center"] = [0.0, 0.0]
        rise = background_rise(Scene.from_case(parse_case(centred, source="centred drop")))
        base["boundary"]["outer"]["pretension"] += rise
        base["name"] = f"alone_loaded_d{_label(loaded_at)}"
        out[base["name"]] = base
    return out


def _drop_values(summary: dict[str, Any], k: int) -> dict[str, Any]:
    d = (summary.get("drops") or [])[k]
    w = d.get("wrinkles") or {}
    return {"N": w.get("number"), "T_I": d.get("T_I"), "L_I": w.get("L_I"),
            "L_O": w.get("L_O")}


def _dev(a: Any, b: Any) -> float:
    if a is None or b is None or not b:
        return math.nan
    return float(a) / float(b) - 1.0


def fvk_rows(pairs: dict[float, dict[str, Any]], alone: dict[float, dict[str, Any]],
             loaded: dict[str, Any] | None = None, loaded_at: float | None = None,
             bands: dict[float, dict[str, Any]] | None = None) -> list[dict[str, Any]]:
    """One row per separation and pair drop: N of the pair drop and of the lone drop, and
    δq = q_pair / q_alone − 1 for T_I, L_I, L_O; with the loaded lone run, its δ too (at
    ``loaded_at``). With ``bands`` ({d: :func:`fvkfem.studies.band.run_band` of the lone
    run}), every row has ``N band alone`` (the lone drop's band of stable N; None where
    none was computed) and the δ against the lone drop's band state of the pair drop's N
    (``dq same N``; None if that N is not in the band). A run that did not end ok with
    the expected drops gives a row with its status and NaN deviations."""
    rows = []
    for d in sorted(pairs):
        p, a = pairs[d], alone.get(d) or {}
        usable = (p.get("status") == "ok" and len(p.get("drops") or []) == 2
                  and a.get("status") == "ok" and len(a.get("drops") or []) == 1)
        for k in range(2):
            row: dict[str, Any] = {"d/R": d, "drop": k + 1,
                                   "status": f"{p.get('status')}/{a.get('status')}"}
            if usable:
                pv, av = _drop_values(p, k), _drop_values(a, 0)
                row.update({"N pair": pv["N"], "N alone": av["N"]})
                row.update({f"d{q}": _dev(pv[q], av[q]) for q in QUANTITIES})
                if loaded is not None:
                    # every row has the loaded columns (the report's table takes its
                    # columns from the first row): None away from ``loaded_at``
                    row["N alone loaded"] = None
                    row.update({f"d{q} loaded": None for q in QUANTITIES})
                if (loaded is not None and d == loaded_at and loaded.get("status") == "ok"
                        and len(loaded.get("drops") or []) == 1):
                    lv = _drop_values(loaded, 0)
                    row["N alone loaded"] = lv["N"]
                    row.update({f"d{q} loaded": _dev(pv[q], lv[q]) for q in QUANTITIES})
                if bands is not None:
                    band = bands.get(d)
                    row["N band alone"] = None if band is None else list(band["band"])
                    same = None if band is None else _band_state(band, pv["N"])
                    row.update({f"d{q} same N": None if same is None else
                                _dev(pv[q], same.get(q)) for q in QUANTITIES})
            else:
                row.update({"N pair": None, "N alone": None,
                            **{f"d{q}": math.nan for q in QUANTITIES}})
                if loaded is not None:
                    row.update({"N alone loaded": None,
                                **{f"d{q} loaded": None for q in QUANTITIES}})
                if bands is not None:
                    row.update({"N band alone": None,
                                **{f"d{q} same N": None for q in QUANTITIES}})
                row["reason"] = p.get("reason") or a.get("reason")
            rows.append(row)
    return rows


def _band_state(band: dict[str, Any], N: Any) -> dict[str, Any] | None:
    """The analysed drop values of a stable band state with N wrinkles (the one seeded
    with N first)."""
    hits = [r for r in band.get("rows") or [] if r.get("converged") and r.get("drop")
            and end_number(r) == N]
    hits.sort(key=lambda r: r.get("seeded N") != N)
    return hits[0].get("drop") if hits else None


def _worst(rows: list[dict[str, Any]], d: float, key: str) -> float:
    vals = [abs(r[key]) for r in rows if r["d/R"] == d and key in r]
    return max(vals) if vals and all(math.isfinite(v) for v in vals) else math.nan


def judge_fvk(rows: list[dict[str, Any]], *, far: float, bounds: dict[str, float]
              ) -> tuple[list[dict[str, Any]], bool]:
    """The FvK criteria (module docstring) as rows of (criterion, value, bound, pass).

    ``bounds``: ``far_T_I``, ``far_extent`` (|δ| at d ≥ far), ``near_L_O`` (|δL_O| at the
    smallest d must exceed it)."""
    ds = sorted({r["d/R"] for r in rows})
    out: list[dict[str, Any]] = []

    def add(criterion: str, value: Any, bound: Any, ok: bool) -> None:
        out.append({"criterion": criterion, "value": value, "bound": bound, "pass": bool(ok)})

    for d in (x for x in ds if x >= far):
        drops = [r for r in rows if r["d/R"] == d]
        # an empty band (no stable end state) is a band: the criterion must fail on it
        band = next((r["N band alone"] for r in drops if r.get("N band alone") is not None),
                    None)
        for r in drops:
            if band is None:
                n_ok = r["N pair"] is not None and r["N pair"] == r["N alone"]
                add(f"d = {d:g} R, drop {r['drop']}: N pair = N alone",
                    f"{r['N pair']} / {r['N alone']}", "equal", n_ok)
            else:
                add(f"d = {d:g} R, drop {r['drop']}: N pair in the lone drop's band of "
                    "stable N", f"{r['N pair']} in {band}", "in the band",
                    r["N pair"] in band)
        if band is not None:
            n_alone = drops[0]["N alone"] if drops else None
            add(f"d = {d:g} R: the lone drop's own N is in its band (its end state is "
                "stable)", f"{n_alone} in {band}", "in the band", n_alone in band)
        add(f"d = {d:g} R: max |dT_I|", _worst(rows, d, "dT_I"), bounds["far_T_I"],
            _worst(rows, d, "dT_I") <= bounds["far_T_I"])
        for q in ("L_I", "L_O"):
            v = _worst(rows, d, f"d{q}")
            add(f"d = {d:g} R: max |d{q}|", v, bounds["far_extent"], v <= bounds["far_extent"])
    if not ds or ds[-1] < far:
        add(f"a pair at d >= {far:g} R", ds[-1] if ds else None, far, False)
    if len(ds) >= 2:
        for q in ("T_I", "L_O"):
            near, fa = _worst(rows, ds[0], f"d{q}"), _worst(rows, ds[-1], f"d{q}")
            add(f"max |d{q}| falls from {ds[0]:g} R to {ds[-1]:g} R", f"{near:.3g} -> {fa:.3g}",
                "falls", fa < near)
        v = _worst(rows, ds[0], "dL_O")
        add(f"d = {ds[0]:g} R: the zones interact, max |dL_O|", v, f"> {bounds['near_L_O']:g}",
            v > bounds["near_L_O"])
    else:
        add("separations", len(ds), ">= 2", False)
    return out, all(r["pass"] for r in out)


def judge_tension_field(table: Any, *, far: float, bounds: dict[str, float]
                        ) -> tuple[list[dict[str, Any]], list[dict[str, Any]], bool]:
    """The tension-field criteria: per separation δq against the loaded lone drop (and
    the plain one, reported); at d ≥ far |δq| ≤ ``tft_far``, at the smallest d
    |δL_O| > ``near_L_O``. Returns (table rows, criteria rows, pass)."""
    rows, crit = [], []
    for r in table.rows:
        row = {"d/R": r.separation, "asymmetry": r.asymmetry}
        for q in QUANTITIES:
            row[f"d{q} loaded"] = _dev(getattr(r, q), r.alone_loaded.get(q))
            row[f"d{q} alone"] = _dev(getattr(r, q), r.alone.get(q))
        rows.append(row)
    for row in (x for x in rows if x["d/R"] >= far):
        v = max(abs(row[f"d{q} loaded"]) for q in QUANTITIES)
        crit.append({"criterion": f"tension field, d = {row['d/R']:g} R: max |dq| against the "
                                  "loaded lone drop", "value": v, "bound": bounds["tft_far"],
                     "pass": bool(v <= bounds["tft_far"])})
    if rows:
        v = abs(rows[0]["dL_O loaded"])
        crit.append({"criterion": f"tension field, d = {rows[0]['d/R']:g} R: the zones "
                                  "interact, |dL_O| against the loaded lone drop",
                     "value": v, "bound": f"> {bounds['near_L_O']:g}",
                     "pass": bool(v > bounds["near_L_O"])})
    if not any(x["d/R"] >= far for x in rows):
        crit.append({"criterion": f"a tension-field separation >= {far:g} R", "value": None,
                     "bound": far, "pass": False})
    return rows, crit, all(c["pass"] for c in crit)


def _picture(fvk: list[dict[str, Any]], tft: list[dict[str, Any]], figdir: Any) -> Any:
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, q in zip(axes, ("T_I", "L_O")):
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.plot([r["d/R"] for r in tft], [100 * r[f"d{q} loaded"] for r in tft], "s-",
                label="tension field vs lone drop at T_pre + ΔA")
        ax.plot([r["d/R"] for r in tft], [100 * r[f"d{q} alone"] for r in tft], "s:",
                label="tension field vs lone drop")
        for k, mk in ((1, "o"), (2, "^")):
            pts = [r for r in fvk if r["drop"] == k]
            ax.plot([r["d/R"] for r in pts], [100 * r[f"d{q}"] for r in pts], mk + "--",
                    label=f"FvK drop {k} vs lone drop (N: " + ", ".join(
                        f"{r['N pair']}/{r['N alone']}" for r in pts) + ")")
        ax.set_xlabel("separation d / R")
        ax.set_ylabel(f"{q} pair / {q} alone − 1 [%]")
        ax.legend(fontsize=7)
    axes[0].set_title("T_I")
    axes[1].set_title("L_O (FvK: amplitude extent; tension field: zone)")
    return save_figure(fig, figdir, "drops_interaction")


def lone_band(folder: Path, name: str, case_text: str, shifts: Sequence[int],
              summary: dict[str, Any]) -> dict[str, Any]:
    """:func:`fvkfem.studies.band.run_band` of the finished lone run ``folder/name``,
    kept in ``folder/name_band.json`` under a key of (its case text, the package source,
    the shifts); reused only under that key, and then its ``provenance`` says so (the
    run, commit and date it was computed at)."""
    run = summary.get("provenance") or {}
    # the run itself, not only its key: a run recomputed under the same key (validate
    # --fresh) has another start and end date, so its band is computed again
    key = run_key(case_text, {"wrinkle_band": list(shifts), "run": run.get("key"),
                              "computed": run.get("computed"),
                              "finished": run.get("finished")})
    f = folder / f"{name}_band.json"
    try:
        hit = json.loads(f.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        hit = None
    if isinstance(hit, dict) and hit.get("key") == key and not fresh_requested():
        return {**hit["band"], "provenance": {**hit["provenance"], "reused": True}}
    try:
        out = run_band(folder / name, shifts)
    except FvkError as exc:    # no band: the criterion fails on it and says why
        return {"band": [], "preferred": None, "rows": [], "path_N": None, "wall_s": 0.0,
                "reason": f"{type(exc).__name__}: {exc}",
                "provenance": {"key": key, "reused": False}}
    commit, dirty = git_state()
    prov = {"key": key, "commit": commit, "dirty": dirty, "computed": utc_now(),
            "source_hash": source_hash(), "wall_s": out["wall_s"], "reused": False}
    write_json(f, {"key": key, "band": out, "provenance": prov})
    return {**out, "provenance": prov}


def fvk_cases(case) -> dict[str, dict[str, Any]]:
    """The validation case's FvK runs by name (:func:`separation_cases` of its params;
    run in the case's folder of the validation cache, ``checks_wrinkles._workdir``)."""
    seps = sorted(float(d) for d in _p(case, "separations", [4.0, 8.0]))
    return separation_cases(dict(_p(case, "scene", {})), float(_p(case, "bendability", 300.0)),
                            seps, refinement=float(_p(case, "refinement", 1.0)),
                            loaded_at=seps[-1])


def check_drops_interaction(case, quick: bool, figdir) -> CheckResult:
    """Two equal drops against their separation: FvK and the 2D tension field."""
    prm = dict(_p(case, "scene", {}))
    eps = float(_p(case, "bendability", 300.0))
    seps = sorted(float(d) for d in _p(case, "separations", [4.0, 8.0]))
    far = float(_p(case, "far", 8.0))
    tft_prm = dict(_p(case, "tension_field", {}))
    bounds = {k: float(v) for k, v in _p(case, "bounds", {}).items()}
    missing = [k for k in ("far_T_I", "far_extent", "near_L_O", "tft_far") if k not in bounds]
    if missing:
        raise ValueError(f"{getattr(case, 'name', 'drops_interaction')}: params.bounds "
                         f"lacks {missing}")
    cases = fvk_cases(case)
    folder = _workdir(case)
    runs = {name: run_folder(yaml.safe_dump(c, sort_keys=False), folder / name)
            for name, c in cases.items()}
    pairs = {d: runs[f"pair_d{_label(d)}"] for d in seps}
    alone = {d: runs[f"alone_d{_label(d)}"] for d in seps}
    shifts = [int(k) for k in _p(case, "band_shifts", [])]
    bands = {d: lone_band(folder, f"alone_d{_label(d)}",
                          yaml.safe_dump(cases[f"alone_d{_label(d)}"], sort_keys=False),
                          shifts, alone[d])
             for d in seps if d >= far and alone[d].get("status") == "ok"} if shifts else None
    rows = fvk_rows(pairs, alone, runs[f"alone_loaded_d{_label(seps[-1])}"], seps[-1],
                    bands=bands)
    crit, ok_fvk = judge_fvk(rows, far=far, bounds=bounds)

    R = float(prm["drop_radius"])
    base = {"name": "drops_interaction_tension_field",
            "sheet": {"radius": float(prm["R_out"]), "thickness": float(prm["thickness"]),
                      "young_modulus": float(prm["young_modulus"]),
                      "poisson_ratio": float(prm["poisson_ratio"])},
            "drops": [],
            "boundary": {"outer": {"type": "clamped", "pretension": float(prm["pretension"])},
                         "slope": "free"},
            "discretization": {"element": "morley", "sector": "none"},
            "model": {"axisymmetric": False, "tension_field": True}}
    drop = {"radius": R, "surface_tension": float(prm["surface_tension"]),
            "contact_angle": float(prm["contact_angle"])}
    table = tension_field_interaction(
        [float(d) for d in tft_prm.get("separations", [4.0, 6.0, 8.0, 12.0])],
        refinement=float(tft_prm.get("refinement", 0.5)), base=base, drop=drop)
    tft_rows, tft_crit, ok_tft = judge_tension_field(table, far=far, bounds=bounds)

    run_rows = [{"run": name, "status": s.get("status"), "DOFs": s.get("dofs"),
                 "wall s": s.get("wall_time_s"),
                 "N": ", ".join(str((d.get("wrinkles") or {}).get("number"))
                                for d in s.get("drops") or []),
                 "onset": next((f"{e.get('eps_inv'):.4g} (m {e.get('critical_m')})"
                                for e in s.get("events") or [] if e.get("event") == "onset"),
                               None),
                 "reason": s.get("reason")} for name, s in runs.items()]
    figures = [_picture(rows, tft_rows, figdir)] if all(
        math.isfinite(r["dT_I"]) for r in rows) else []
    far_rows = [r for r in rows if r["d/R"] >= far]
    txt = "; ".join(f"d = {r['d/R']:g} R drop {r['drop']}: N {r['N pair']}/{r['N alone']}, "
                    f"dT_I {r['dT_I']:+.2%}, dL_O {r['dL_O']:+.2%}" for r in far_rows)
    near = [r for r in rows if r["d/R"] == seps[0]]
    summary = (f"FvK at eps^-1 = {eps:g}, pairs at d = {', '.join(_label(d) for d in seps)} R "
               f"against one drop alone: {txt}; at {seps[0]:g} R N "
               + ", ".join(str(r["N pair"]) for r in near)
               + f", max |dL_O| {_worst(rows, seps[0], 'dL_O'):.1%}; "
               f"{sum(c['pass'] for c in crit)}/{len(crit)} FvK and "
               f"{sum(c['pass'] for c in tft_crit)}/{len(tft_crit)} tension-field criteria hold")
    band_rows = [{"d/R": d, "shift": r["shift"], "seeded N": r["seeded N"], "N": end_number(r),
                  "converged": r.get("converged"), "iterations": r.get("iterations"),
                  "(E - E path)/|E path|": _rel_energy(b, r),
                  **{q: (r.get("drop") or {}).get(q) for q in ("T_I", "L_I", "L_O",
                                                               "amplitude")},
                  "s": r.get("seconds")}
                 for d, b in (bands or {}).items() for r in b["rows"]]
    if bands:
        summary += "; the lone drop's band of stable N: " + "; ".join(
            f"at {d:g} R {b['band']} (least energy at {b['preferred']}; "
            + (f"not computed: {b['reason']}" if b.get("reason") else
               "reused: " + describe(b["provenance"]) if b["provenance"].get("reused")
               else f"computed in {b['wall_s']:.0f} s") + ")" for d, b in bands.items())
    return CheckResult(ok_fvk and ok_tft, summary,
                       tables=[("FvK runs", run_rows),
                               ("FvK: pair against the lone drop", rows),
                               *([("The lone drop's band of stable wrinkle numbers "
                                   "(studies.band)", band_rows)] if band_rows else []),
                               ("Criteria", crit + tft_crit),
                               ("Tension field: pair against the lone drop", tft_rows)],
                       figures=figures,
                       measured={"fvk": rows, "criteria": crit + tft_crit,
                                 "tension_field": tft_rows, "band": band_rows})


def _rel_energy(band: dict[str, Any], row: dict[str, Any]) -> float | None:
    """(E − E(s = 0)) / |E(s = 0)| of a band row (None without either energy)."""
    e0 = next((r.get("energy") for r in band["rows"] if r["shift"] == 0), None)
    e = row.get("energy")
    return None if e is None or not e0 else (float(e) - float(e0)) / abs(float(e0))
