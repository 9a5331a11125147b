"""Validation checks of the 2D tension-field (relaxed membrane) solver.

Each ``check_*`` has the runner's signature ``check(case, quick, figdir) -> CheckResult``;
levels, windows and bounds come from ``case.params`` (``*_quick`` keys for --quick).

* :func:`check_tft_centred_drop`: a centred drop on a clamped sheet (gmsh mesh of
  ``tension_field_spec``) against the paper's leading-order tension-field solution
  (App. A.2.2 with the finite-R_out clamped relation, ``fvkfem.theory.finite_size.predict``):
  T_I, T_O, L_I, L_O, phi over tau_bar in [0.01, 0.2] at gamma/Y = 1e-5, theta = 90 deg
  (phi compared as the slope jump, the small-slope angle of the theory; atan of it is
  reported beside).
  At theta = 90 deg the relaxed FvK membrane is exactly scale invariant (no in-plane line
  force; N ~ (gamma^2 Y)^(1/3), zeta ~ R (gamma/Y)^(1/3)), so the leading order is its exact
  solution at every gamma/Y. The finite-gamma/Y correction exists only for theta != 90 deg
  (in-plane line force gamma cos theta, T_O - T_I = gamma cos theta, relative size
  (gamma/Y)^(1/3) cos theta / T_bar): the full check also runs theta = 60 deg at several
  gamma/Y, fits the exponent of the deviation (expected 1/3) and extrapolates to
  gamma/Y -> 0 (a fitted approach to the leading order; no separate 1D reference).
* :func:`check_tft_lame_annulus`: the annulus pulled at T_in and T_out against the
  finite-R_out TFT closed form (``fvkfem.theory.closed_forms.lame_tension_field``): L,
  sigma_tt = 0 and r sigma_rr = T_in R_in in the wrinkled zone.
* :func:`check_tft_convergence`: the centred drop at refinements r (h ~ 1/r): fitted
  rate of the T_I, T_O, phi errors, absolute bounds on all five quantities.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from fvkfem.analysis.profiles import polar_fields
from fvkfem.case.loader import parse_case
from fvkfem.case.scene import Scene
from fvkfem.theory.closed_forms import lame_tension_field
from fvkfem.theory.finite_size import SheetDrop, predict
from fvkfem.theory.tension_field import solve_tension_field
from fvkfem.validation.checks_fem import _params, fit_rate
from fvkfem.validation.runner import CheckResult
from fvkfem.workflow.tension_field import solve_tension_field_2d

__all__ = ["drop_scene", "drop_run", "check_tft_centred_drop", "check_tft_lame_annulus",
           "check_tft_convergence"]

E, THICK, NU, R = 1e9, 1e-6, 0.3, 1e-3       # Y = 1e3 N/m


def drop_scene(tau_bar: float, gamma_tilde: float = 1e-5, theta: float = 90.0,
               rho: float | None = None):
    """(Scene, leading-order prediction) of a centred drop on a clamped sheet whose far
    field is tau_bar; R_out = max(8, 2.5 L_O) R unless ``rho`` is given."""

    gamma = gamma_tilde * E * THICK
    if rho is None:
        rho = max(8.0, 2.5 * solve_tension_field(tau_bar).L_O)
    sd = SheetDrop(E, THICK, NU, gamma, theta, R=R, R_out=rho * R)
    pred = predict(sd, T_inf=tau_bar * sd.stress_scale)
    case = parse_case({"name": "tft_drop",
                       "sheet": {"radius": rho * R, "thickness": THICK, "young_modulus": E,
                                 "poisson_ratio": NU},
                       "drops": [{"radius": R, "center": [0.0, 0.0], "surface_tension": gamma,
                                  "contact_angle": theta}],
                       "boundary": {"outer": {"type": "clamped", "pretension": pred.T_pre},
                                    "slope": "free"}})
    return Scene.from_case(case), pred


def drop_run(tau_bar: float, gamma_tilde: float = 1e-5, theta: float = 90.0,
             refinement: float = 1.0, eta: float | None = None) -> dict[str, Any]:
    """One centred-drop run: measured values, relative errors against the leading order."""

    sc, pred = drop_scene(tau_bar, gamma_tilde, theta)
    res = solve_tension_field_2d(sc, refinement=refinement, eta=eta, keep_fields=False)
    d = res.to_dict()
    dr = d["drops"][0]
    z = dr["wrinkled_zone"] or {}
    # the theory's phi is the small-slope (FvK) angle, i.e. the slope jump; the measured
    # angle atan(slope) differs from it by -phi^3/3 (reported as "err phi angle")
    meas = {"T_I": dr["T_I"], "T_O": dr["T_O"], "phi": dr["slope_jump"], "L_I": z.get("L_I"),
            "L_O": z.get("L_O")}
    ref = {"T_I": pred.T_I, "T_O": pred.T_O, "phi": pred.phi, "L_I": pred.L_I, "L_O": pred.L_O}
    rel = {k: (meas[k] / ref[k] - 1.0) if meas[k] is not None else math.inf for k in meas}
    for v in rel.values():
        if not math.isfinite(v):
            raise FloatingPointError(f"tau_bar = {tau_bar}: non-finite or missing value {rel}")
    ch = d["regularization"]["change_from_10_eta"]
    reg = max(abs(ch.get(f"drop1.{k}", 0.0) / ref[k]) for k in ref)
    return {"tau_bar": tau_bar, "gamma/Y": gamma_tilde, "theta": theta,
            "R_out/R": sc.outer_radius_nd, "refinement": refinement, "dofs": d["dofs"],
            "newton": d["newton_iterations"], "time": d["wall_time_s"],
            **{f"err {k}": v for k, v in rel.items()},
            "err phi angle": dr["phi"] / pred.phi - 1.0, "max change at 10 eta": reg, "T_I_bar": dr["T_I"] / pred.stress_scale,
            "T_I_trace err": dr["T_I_trace"] / pred.T_I - 1.0,
            "ray alignment": d["ray_alignment"], "_meas": meas, "_ref": ref,
            "_lead_bar": pred.T_I_bar}


def _public(row: dict) -> dict:
    return {k: v for k, v in row.items() if not k.startswith("_")}


def check_tft_centred_drop(case, quick: bool, figdir: Path) -> CheckResult:
    """T_I, T_O, L_I, L_O and phi within ``tolerance`` of the leading-order TFT over the
    tau_bar list (theta = 90 deg, gamma/Y = 1e-5); full mode adds the theta = 60 deg
    finite-gamma/Y study (exponent window, extrapolated T_I within ``tolerance``)."""
    taus = [float(t) for t in _params(case, "tau_bars", [0.01, 0.05, 0.2], quick)]
    gt = float(_params(case, "gamma_tilde", 1e-5))
    ref_f = float(_params(case, "refinement", 1.0, quick))
    tol = float(_params(case, "tolerance", 0.01))
    rows = [drop_run(t, gt, 90.0, ref_f) for t in taus]
    keys = ("T_I", "T_O", "phi", "L_I", "L_O")
    worst = max(abs(r[f"err {k}"]) for r in rows for k in keys)
    ok = worst <= tol
    tables = [("theta = 90 deg, gamma/Y = %g (reference: leading-order TFT, exact for this "
               "model at theta = 90 deg)" % gt, [_public(r) for r in rows])]
    summary = (f"centred drop, tau_bar {taus[0]:g}..{taus[-1]:g}: worst |error| of T_I, T_O, "
               f"phi, L_I, L_O = {worst:.2e} (tolerance {tol:g})")
    measured: dict[str, Any] = {"rows": [_public(r) for r in rows], "worst": worst}
    fin = _params(case, "finite_gamma", None, quick)
    if fin:
        th = float(fin.get("theta", 60.0))
        tb = float(fin.get("tau_bar", 0.1))
        gts = [float(g) for g in fin["gamma_tilde"]]
        frows = [drop_run(tb, g, th, ref_f) for g in gts]
        x = np.array(gts) ** (1.0 / 3.0)
        Tb = np.array([r["T_I_bar"] for r in frows])
        dev = np.array([r["err T_I"] for r in frows])
        p = fit_rate(gts, dev)
        A = np.vstack([np.ones_like(x), x]).T
        (c0, c1), *_ = np.linalg.lstsq(A, Tb, rcond=None)
        T0_bar = frows[0]["_lead_bar"]
        ext_err = c0 / T0_bar - 1.0
        window = fin.get("exponent_window", [0.25, 0.42])
        ok_f = window[0] <= p <= window[1] and abs(ext_err) <= tol
        ok = ok and ok_f
        tables.append((f"theta = {th:g} deg, tau_bar = {tb:g}: finite gamma/Y (reference: "
                       "leading order; the deviation is the in-plane line force gamma cos "
                       "theta)", [_public(r) for r in frows]))
        tables.append(("Fit T_I_bar = c0 + c1 (gamma/Y)^(1/3)",
                       [{"exponent of |err T_I| vs gamma/Y": p, "window": str(window),
                         "c0 (extrapolated)": c0, "c1": c1, "leading order T_I_bar": T0_bar,
                         "err of c0": ext_err}]))
        summary += (f"; theta = {th:g} deg: T_I deviation ~ (gamma/Y)^{p:.2f} (window "
                    f"{window}), extrapolated to gamma/Y -> 0 within {ext_err:+.1e}")
        measured.update(finite_gamma=[_public(r) for r in frows], exponent=p,
                        extrapolated_error=ext_err)
    return CheckResult(ok, summary, tables=tables, measured=measured)


def annulus_run(tau: float, R_out_over_R_in: float = 4.0, refinement: float = 1.0
                ) -> dict[str, Any]:
    """Lamé annulus (R_in = 1 mm, T_out = 0.1 N/m, T_in = tau T_out) by the 2D TFT solver."""

    Rin, Tout = 1e-3, 0.1
    Rout = R_out_over_R_in * Rin
    case = parse_case({"name": "tft_annulus",
                       "sheet": {"radius": Rout, "inner_radius": Rin, "thickness": THICK,
                                 "young_modulus": E, "poisson_ratio": NU},
                       "boundary": {"outer": {"type": "load", "tension": Tout},
                                    "inner": {"type": "load", "tension": tau * Tout},
                                    "slope": "free"}})
    sc = Scene.from_case(case)
    res = solve_tension_field_2d(sc, refinement=refinement)
    tf = lame_tension_field(tau * Tout, Tout, Rin, Rout)
    d = res.to_dict()
    pf = polar_fields(res.quadrature, (0.0, 0.0))
    r = pf["r"]
    sel = (r > 1.02) & (r < 0.95 * tf.L / Rin)
    Tin = tau * Tout / sc.Y
    return {"T_in/T_out": tau, "tau_c": tf.tau_c, "R_out/R_in": R_out_over_R_in,
            "L/R_in": d["annulus"]["L"] / Rin, "L theory/R_in": tf.L / Rin,
            "err L": d["annulus"]["L"] / tf.L - 1.0,
            "spread L/R_in": (d["annulus"]["L_max"] - d["annulus"]["L_min"]) / Rin,
            "max |s_tt|/T_out": float(np.max(np.abs(pf["sigma_tt"][sel])) / (Tout / sc.Y)),
            "rms(r s_rr - T_in R_in)/T_in R_in": float(
                np.sqrt(np.mean((pf["sigma_rr"][sel] * r[sel] - Tin) ** 2)) / Tin),
            "dofs": d["dofs"], "newton": d["newton_iterations"], "time": d["wall_time_s"]}


def check_tft_lame_annulus(case, quick: bool, figdir: Path) -> CheckResult:
    """L within ``tolerance``; sigma_tt and r sigma_rr - T_in R_in within ``stress_bound``."""
    taus = [float(t) for t in _params(case, "taus", [2.5, 3.0, 3.5], quick)]
    rho = float(_params(case, "R_out_over_R_in", 4.0))
    tol = float(_params(case, "tolerance", 0.01))
    sb = float(_params(case, "stress_bound", 1e-3))
    rows = [annulus_run(t, rho, float(_params(case, "refinement", 1.0, quick))) for t in taus]
    worst = max(abs(r["err L"]) for r in rows)
    worst_s = max(max(r["max |s_tt|/T_out"], r["rms(r s_rr - T_in R_in)/T_in R_in"])
                  for r in rows)
    ok = worst <= tol and worst_s <= sb
    return CheckResult(ok, f"annulus R_out = {rho:g} R_in, T_in/T_out {taus}: worst |err L| "
                           f"{worst:.2e} (tolerance {tol:g}); sigma_tt, r sigma_rr - T_in R_in "
                           f"in the zone <= {worst_s:.1e} (bound {sb:g})",
                       tables=[("Annulus (reference: finite-R_out TFT closed form)", rows)],
                       measured={"rows": rows})


def check_tft_convergence(case, quick: bool, figdir: Path) -> CheckResult:
    """Fitted h-rate (h ~ 1/refinement) of the T_I, T_O, phi errors in ``rate_window`` over
    >= 3 refinements; every quantity below ``bound`` on the finest level."""
    tb = float(_params(case, "tau_bar", 0.1))
    refs = [float(r) for r in _params(case, "refinements", [0.7, 1.0, 1.4], quick)]
    window = _params(case, "rate_window", [1.5, 3.0])
    bound = float(_params(case, "bound", 3e-3, quick))
    eta = float(_params(case, "eta", 1e-8))
    rows = [drop_run(tb, 1e-5, 90.0, r, eta=eta) for r in refs]
    h = 1.0 / np.array(refs)
    rates = {k: fit_rate(h, [r[f"err {k}"] for r in rows]) for k in ("T_I", "T_O", "phi")}
    finest = {k: abs(rows[-1][f"err {k}"]) for k in ("T_I", "T_O", "phi", "L_I", "L_O")}
    ok = all(window[0] <= p <= window[1] for p in rates.values()) and \
        all(v <= bound for v in finest.values())
    summary = ("rates vs h: " + ", ".join(f"{k} {p:.2f}" for k, p in rates.items())
               + f" (window {window}); finest errors max {max(finest.values()):.1e} "
               f"(bound {bound:g})")
    return CheckResult(ok, summary, tables=[
        ("Fit", [{**{f"rate {k}": p for k, p in rates.items()}, "window": str(window),
                  **{f"finest {k}": v for k, v in finest.items()}, "bound": bound}]),
        ("Levels", [_public(r) for r in rows])],
        measured={"rows": [_public(r) for r in rows], "rates": rates})
