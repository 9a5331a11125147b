"""Wrinkled states on cyclic sectors: parameter studies that a user would run by hand.

A single centred drop (or an annulus) is invariant under rotations, so a wrinkled state
with m wrinkles lives on a sector of angle 2π/m with cyclic sides (issue 7). The studies
here generate ordinary case files, run them through :func:`fvkfem.pipeline.run` (the path
a user takes: mesh → 1D state → 2D Newton → stability → branch switch → analysis) and
collect the summaries:

* :func:`tft_series` — the same scene at increasing bendability ε⁻¹ (sector of the 1D
  critical m at each ε⁻¹): the approach to tension-field theory (hoop stress, T_I, L_I,
  L_O) and the wrinkle number against ε⁻¹;
* :func:`m_scan` — one scene on sectors of neighbouring m: the energy gain of wrinkling
  per full sheet, ΔE(m) = (E_wrinkled − E_axisymmetric)·(2π/α), each measured on its own
  mesh (the difference removes most of the discretisation error common to both states);
  the preferred wrinkle number minimises ΔE.

Scenes are given by their nondimensional groups (:class:`DropGroups`); the physical case
uses R = 1 mm and Y = 72.6 N/m (any choice gives the same nondimensional problem).
"""

from __future__ import annotations

import math
import time  # noqa: F401  (tests pause the wait for a live run through it)
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np
import yaml

from fvkfem.analysis.tension_field import stress_extent
from fvkfem.studies.runs import run_folder

R_DROP = 1.0e-3       # m
Y_SHEET = 72.6        # N/m


def _run_sections(sector, refinement: float, continuation: dict | None,
                  stability: bool) -> dict[str, Any]:
    """The case sections every study run shares (Morley, no fields or pictures)."""
    out: dict[str, Any] = {
        "loads": {"pressure": 0.0},
        "discretization": {"element": "morley", "refinement": refinement, "sector": sector},
        "model": {"axisymmetric": False, "stability": stability},
        "output": {"fields": False, "pictures": False},
    }
    if continuation:
        out["continuation"] = continuation
    return out


@dataclass(frozen=True)
class DropGroups:
    """A single centred drop on a clamped, pre-tensioned disc, by its groups.

    γ̃ = γ/Y, τ̄∞ = T_pre/(γ² Y sin²θ)^{1/3}, ε⁻¹ = γR²/B, θ_Y, R_out/R, ν.
    """

    gamma_tilde: float
    tau_bar: float
    eps_inv: float
    theta_deg: float = 90.0
    R_out: float = 8.0
    nu: float = 0.3

    def physical(self) -> dict[str, float]:
        """SI values: γ = γ̃Y, T_pre = τ̄(γ²Y sin²θ)^{1/3}, B = γR²/ε⁻¹ = Y t²/(12(1−ν²))."""
        g = self.gamma_tilde * Y_SHEET
        s = math.sin(math.radians(self.theta_deg))
        T_pre = self.tau_bar * (g * g * Y_SHEET * s * s) ** (1.0 / 3.0)
        B = g * R_DROP**2 / self.eps_inv
        t = math.sqrt(12.0 * (1.0 - self.nu**2) * B / Y_SHEET)
        return {"gamma": g, "T_pre": T_pre, "B": B, "thickness": t, "E": Y_SHEET / t}

    def case(self, name: str, *, sector: str | float = "auto", refinement: float = 1.0,
             continuation: dict | None = None, stability: bool = True) -> dict[str, Any]:
        p = self.physical()
        c: dict[str, Any] = {
            "name": name,
            "sheet": {"radius": self.R_out * R_DROP, "inner_radius": None,
                      "thickness": p["thickness"], "young_modulus": p["E"],
                      "poisson_ratio": self.nu},
            "drops": [{"radius": R_DROP, "center": [0.0, 0.0], "surface_tension": p["gamma"],
                       "contact_angle": self.theta_deg}],
            "boundary": {"outer": {"type": "clamped", "pretension": p["T_pre"]},
                         "slope": "free"},
            **_run_sections(sector, refinement, continuation, stability),
        }
        return c


@dataclass(frozen=True)
class AnnulusGroups:
    """The Lamé annulus pulled at both edges, by its groups.

    t_in = T_in/Y (strain level), tau = T_in/T_out, ε⁻¹ = T_in R_in²/B, R_out/R_in, ν.
    """

    t_in: float
    tau: float
    eps_inv: float
    R_out: float = 8.0
    nu: float = 0.3

    def physical(self) -> dict[str, float]:
        T_in = self.t_in * Y_SHEET
        B = T_in * R_DROP**2 / self.eps_inv
        t = math.sqrt(12.0 * (1.0 - self.nu**2) * B / Y_SHEET)
        return {"T_in": T_in, "T_out": T_in / self.tau, "B": B, "thickness": t,
                "E": Y_SHEET / t}

    def case(self, name: str, *, sector: str | float = "auto", refinement: float = 1.0,
             continuation: dict | None = None, stability: bool = True) -> dict[str, Any]:
        p = self.physical()
        c: dict[str, Any] = {
            "name": name,
            "sheet": {"radius": self.R_out * R_DROP, "inner_radius": R_DROP,
                      "thickness": p["thickness"], "young_modulus": p["E"],
                      "poisson_ratio": self.nu},
            "drops": [],
            "boundary": {"outer": {"type": "load", "tension": p["T_out"]},
                         "inner": {"type": "load", "tension": p["T_in"]}, "slope": "free"},
            **_run_sections(sector, refinement, continuation, stability),
        }
        return c


def write_case(case: dict, folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{case['name']}.yaml"
    path.write_text(yaml.safe_dump(case, sort_keys=False))
    return path


def run_case(case: dict, folder: Path, *, allow_coarse: bool = False,
             verbose: bool = False, reuse: bool = True) -> dict[str, Any]:
    """Run one generated case through the pipeline in ``folder/<name>``; a failure is
    returned, not raised (:func:`fvkfem.studies.runs.run_folder`).

    ``reuse``: a finished run of the identical case text by the same code (the provenance
    key: case text, source hash of the package, ``allow_coarse``) is read back instead of
    recomputed, so an interrupted study resumes where it stopped; ``reuse=False``
    recomputes.
    """
    out = folder / case["name"]
    summary = run_folder(yaml.safe_dump(case, sort_keys=False), out,
                         options={"allow_coarse": bool(allow_coarse)}, fresh=not reuse,
                         verbose=verbose)
    prov = summary.get("provenance") or {}
    if prov.get("reused"):
        summary["_reused"] = True
        return _with_stress_extent(summary, out)
    summary["_wall_s"] = prov.get("wall_s")
    return summary


def _with_stress_extent(summary: dict, out: Path) -> dict:
    """Add the stress-based extent to a summary written before the analysis measured it.

    Same function as the analysis (:func:`fvkfem.analysis.tension_field.stress_extent`)
    on the run's own saved angle-averaged profiles (``profiles.npz``, SI units).
    """
    if "stress_extent" in summary or not (out / "profiles.npz").is_file():
        return summary
    p = np.load(out / "profiles.npz")
    side = "_dry" if "r_dry" in p else ""
    ext = stress_extent(p["r" + side], p["srr" + side], p["stt" + side],
                        float(summary["scene"]["outer_radius"])).to_dict()
    summary["stress_extent"] = ext
    th, err = summary.get("theory") or {}, summary.setdefault("errors", {})
    refs = {"vs_tension_field": (th.get("tension_field") or {}).get("L"),
            "vs_leading_order": (th.get("leading_order") or {}).get("L_O")}
    for key, L_ref in refs.items():
        if L_ref and key in err:
            for name, v in (("L_O_stress", ext["lame_fit"]), ("L_O_crossing", ext["crossing"])):
                err[key][name] = None if v is None else (v - L_ref) / abs(L_ref)
    return summary


# ------------------------------------------------------------------------ measurements
def point_record(summary: dict[str, Any]) -> dict[str, Any]:
    """The numbers of one run that a study needs (None when not measured)."""
    wr = summary.get("wrinkles") or {}
    hoop = summary.get("hoop_stress") or {}
    lo = (summary.get("errors") or {}).get("vs_leading_order") or {}
    tf_err = (summary.get("errors") or {}).get("vs_tension_field") or {}
    ext = summary.get("stress_extent") or {}
    sw = _switch_event(summary)
    sector = summary.get("sector_deg")
    copies = 360.0 / sector if sector else 1.0
    rec = {
        "status": summary.get("status"), "reason": summary.get("reason"),
        "eps_inv": (summary.get("scene") or {}).get("bendability"),
        "sector_deg": sector, "sector_m": round(copies) if sector else None,
        "dofs": summary.get("dofs"), "wall_s": summary.get("wall_time_s"),
        "newton_iterations": summary.get("newton_iterations"),
        "N": wr.get("number"), "amplitude": wr.get("amplitude"),
        "L_I": wr.get("L_I"), "L_O": wr.get("L_O"), "T_I": summary.get("T_I"),
        "err_T_I": lo.get("T_I"), "err_L_I": lo.get("L_I"), "err_L_O": lo.get("L_O"),
        "err_phi": lo.get("phi"),
        "err_L_tension_field": tf_err.get("L_O"),
        "L_O_stress": ext.get("lame_fit"), "L_O_crossing": ext.get("crossing"),
        "stress_fit_misfit": ext.get("misfit"),
        "err_L_stress": tf_err.get("L_O_stress", lo.get("L_O_stress")),
        "err_L_crossing": tf_err.get("L_O_crossing", lo.get("L_O_crossing")),
        "hoop_mean": hoop.get("mean_over_S"), "hoop_min": hoop.get("min_over_S"),
        "hoop_axisym_mean": hoop.get("axisymmetric_mean_over_S"),
        "hoop_axisym_min": hoop.get("axisymmetric_min_over_S"),
        "switched": sw is not None,
        # no ΔE where the end-point's unwrinkled state was not reached (energy_gain)
        "dE_full": None if sw is None or sw.get("energy_axisymmetric") is None else
        (sw["energy_wrinkled"] - sw["energy_axisymmetric"]) * copies,
        "E_axisym_full": None if sw is None or sw.get("energy_axisymmetric") is None
        else sw["energy_axisymmetric"] * copies,
    }
    return rec


def _switch_event(summary: dict) -> dict | None:
    """The energies of the final state: the path's end-point "energy gain" event, else the
    branch switch of a single solve (None if the run never wrinkled)."""
    evs = summary.get("events") or []
    for kind in ("energy gain", "onset"):
        for ev in reversed(evs):
            if ev.get("event") == kind and "energy_wrinkled" in ev:
                return ev
    return None


# ------------------------------------------------------------------------ studies
def tft_series(groups: DropGroups, eps_values: Sequence[float], folder: Path, *,
               refinement: float = 1.0, allow_coarse: bool = False,
               log: Callable[[str], None] = print) -> list[dict[str, Any]]:
    """Run ``groups`` at each ε⁻¹ on the sector of the 1D critical m (``sector: auto``)."""
    rows = []
    for e in eps_values:
        g = DropGroups(**{**asdict(groups), "eps_inv": float(e)})
        name = f"tft_g{groups.gamma_tilde:.0e}_t{groups.tau_bar:g}_e{e:.3g}".replace("+", "")
        s = run_case(g.case(name, refinement=refinement), folder, allow_coarse=allow_coarse)
        row = {"gamma_tilde": groups.gamma_tilde, "tau_bar": groups.tau_bar,
               **point_record(s), "eps_inv": float(e)}
        rows.append(row)
        log(f"  eps^-1 = {e:9.4g}: {row['status']}, m = {row['sector_m']}, N = {row['N']}, "
            f"hoop mean/S = {_fmt(row['hoop_mean'])} (axisym {_fmt(row['hoop_axisym_mean'])}), "
            f"T_I err = {_fmt(row['err_T_I'])}, {row['dofs']} DOFs, {_fmt(row['wall_s'])} s")
    return rows


def m_scan(groups: "DropGroups | AnnulusGroups", m_values: Iterable[int], folder: Path, *,
           refinement: float = 1.0, allow_coarse: bool = False, path_from: float | None = None,
           log: Callable[[str], None] = print) -> list[dict[str, Any]]:
    """Energy gain of wrinkling per full sheet on sectors 360/m for each m.

    ``path_from``: reach ε⁻¹ by continuation in bendability from this value on the same
    sector (onset, branch switch and the wrinkled branch followed; the gain is measured at
    the end, :func:`fvkfem.workflow.solve.energy_gain`) instead of one solve at ε⁻¹: far past
    the onset a single solve's energy descent from the axisymmetric state is slow.
    """
    rows = []
    cont = None if path_from is None else {"parameter": "bendability", "start": float(path_from)}
    for m in m_values:
        name = f"mscan_e{groups.eps_inv:.3g}_m{m}".replace("+", "")
        if path_from is not None:
            name += f"_from{path_from:.3g}".replace("+", "")
        s = run_case(groups.case(name, sector=360.0 / m, refinement=refinement,
                                 continuation=cont), folder, allow_coarse=allow_coarse)
        row = {"m": int(m), **point_record(s)}
        rows.append(row)
        log(f"  m = {m:4d}: {row['status']}, switched = {row['switched']}, "
            f"dE/E = {_fmt(_rel_gain(row))}, N = {row['N']}, {row['dofs']} DOFs, "
            f"{_fmt(row['wall_s'])} s")
    return rows


def bracket_preferred_m(groups: "DropGroups | AnnulusGroups", m0: int, folder: Path, *,
                        ratio: float = 1.25, max_runs: int = 7, refinement: float = 1.0,
                        allow_coarse: bool = False, path_from: float | None = None,
                        log: Callable[[str], None] = print) -> dict[str, Any]:
    """Walk m geometrically (×ratio) from ``m0`` until ΔE(m) has an interior minimum.

    Returns ``{"rows", "m_best", "N_star"}``: ``m_best`` the sampled argmin, ``N_star``
    the vertex of the parabola through the three samples around it in ln m (None if the
    minimum is not bracketed within ``max_runs``).
    """
    seen: dict[int, dict] = {}

    def at(m: int) -> dict:
        m = max(3, int(m))
        if m not in seen:
            seen[m] = m_scan(groups, [m], folder, refinement=refinement,
                             allow_coarse=allow_coarse, path_from=path_from, log=log)[0]
        return seen[m]

    def gain(m: int) -> float:
        r = at(m)
        return r["dE_full"] if r.get("dE_full") is not None else 0.0

    ms = sorted({max(3, round(m0 / ratio)), m0, round(m0 * ratio)})
    for m in ms:
        gain(m)
    while len(seen) < max_runs:
        order = sorted(seen)
        best = min(order, key=gain)
        if best == order[0] and best > 3:
            gain(max(3, round(best / ratio)) if round(best / ratio) < best else best - 1)
        elif best == order[-1]:
            gain(round(best * ratio) if round(best * ratio) > best else best + 1)
        else:
            break
    order = sorted(seen)
    best = min(order, key=gain)
    out = {"rows": [seen[m] for m in order], "m_best": best, "N_star": None}
    i = order.index(best)
    if 0 < i < len(order) - 1 and gain(best) < 0:
        x = np.log(np.array(order[i - 1:i + 2], float))
        y = np.array([gain(m) for m in order[i - 1:i + 2]])
        a, b, _ = np.polyfit(x, y, 2)
        if a > 0:
            out["N_star"] = float(np.exp(-b / (2 * a)))
    return out


def _rel_gain(row: dict) -> float | None:
    if row.get("dE_full") is None or not row.get("E_axisym_full"):
        return None
    return row["dE_full"] / abs(row["E_axisym_full"])


def preferred_m(rows: Sequence[dict]) -> int | None:
    """The m with the lowest energy gain ΔE (None if no sector wrinkled)."""
    ok = [r for r in rows if r.get("dE_full") is not None]
    if not ok:
        return None
    return int(min(ok, key=lambda r: r["dE_full"])["m"])


def loglog_slope(x: Sequence[float], y: Sequence[float]) -> tuple[float, float]:
    """Least-squares slope and intercept of log|y| against log x."""
    lx, ly = np.log(np.asarray(x, float)), np.log(np.abs(np.asarray(y, float)))
    A = np.vstack([lx, np.ones_like(lx)]).T
    (k, c), *_ = np.linalg.lstsq(A, ly, rcond=None)
    return float(k), float(c)


def _fmt(v) -> str:
    return "None" if v is None else f"{v:.4g}"
