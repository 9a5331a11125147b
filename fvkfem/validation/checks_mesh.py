"""Validation of the mesh sizing behind ``discretization.tolerance`` (issue 15).

Scenes (:class:`MeshScene`): one centred drop (R = 1 mm, gamma = 0.072 N/m) on a sheet
R_out = rho R, given by gamma/Y, theta, eps^-1 = gamma R^2/B, tau_bar_inf (the outer
tension over (gamma^2 Y sin^2 theta)^(1/3)), the outer condition (load / clamped) and
the slope condition (free / clamped); every scene is taut (tau_bar_inf > 0.2297), so the
1D full FvK solution of the same case (:mod:`fvkfem.theory.axisym_fvk`, through the
reference phase of the pipeline) is exact for it.

A measurement (:func:`measure`) runs the pipeline's phases on the case a user would write
(reference, mesh plan, mesh, problem, Newton from the projected 1D state, analysis),
with the default mesh of the case's tolerance or a given spec, and reports for T_I, T_O,
w(0) and phi (the summary's values):

* the *discretisation error*: the quantity measured on the 2D state minus the same
  measurement (the analysis' bins, window and fit, :mod:`fvkfem.analysis.profiles`)
  applied to the exact 1D fields at the same quadrature points, relative to the 1D value
  (w(0), a point value, against the 1D w(0) directly). This is what the mesh decides;
* ``phi_capped``: the analysis capped a phi slope window (l* not << the wet radius or
  the dry width); phi is then left out of ``worst``;
* the *definition offset*: that measurement of the exact fields against the 1D value
  (T_I = N_rr(R-), phi_fit of the 1D solution) -- the analysis' own floor, reported and
  not charged to the mesh. The replicated measurement is checked to reproduce the
  summary's T_I, T_O and phi on the 2D state to 1e-9.

The case (:func:`check_mesh_tolerance`):

1. *calibration*: per element, one feature of the mesh varied at a time on the
   calibration scenes (``n_theta`` of the layers or the isotropic size, the first layer
   h0/l*, the growth) about the tolerance's own spec; the constant of each term of
   :data:`fvkfem.geometry.accuracy.MODELS` is re-fitted as the largest
   ``(|e| - |e_base|) / x^p`` over quantities, scenes and levels, and must not exceed the
   stated one (the model is conservative where it was calibrated). A level of a size
   across the drop's contact line (h0 of the layered elements, h_iso of Morley) above
   the sizing's window cap at the largest tolerance a case may ask for
   (``ContactRule.window_cap`` at :data:`TOLERANCE_MAX`, h_over_window x max(2 l*,
   0.02 R)) is a mesh the sizing never builds at refinement 1: it is run and listed, not
   fitted (measured: Morley on C3, l* = R/42, at 3 l* > cap 2.45 l*: T_O error 2.8e-2,
   against 3.7e-3 at the base, which the cap holds at 2.45 l*). The cap is the contact
   line's (edge and hole lines have their own, from R_out and R_in), with l* of the 1D
   FvK solution (the sizing's l* comes from the leading-order T_I, within a few %);
2. *verification*: the pipeline's default mesh at the element's tolerance, for every
   element, on scenes that the calibration did not use: every discretisation error
   within the tolerance (phi left out where the analysis capped its windows);
3. *cost*: error against DOFs and against wall time (mesh + set-up + Newton) for every
   element at tolerances ``cost_tolerances`` on one scene.
"""

from __future__ import annotations

import math
import tempfile
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any, Optional

import numpy as np

from fvkfem.analysis.profiles import polar_fields
from fvkfem.case.loader import parse_case
from fvkfem.case.schema import Discretization
from fvkfem.case.scene import Scene
from fvkfem.geometry import (Layers, MeshSpec, build_mesh, estimate, fit_layers,
                             geometry_from_scene, memory_estimate)
from fvkfem.geometry.accuracy import MODELS, SHARES, contact_rule, layer_count
from fvkfem.geometry.cache import private_mesh_cache
from fvkfem.numerics.context import SolverContext
from fvkfem.numerics.continuation import equilibrium
from fvkfem.validation.checks_fem import _two_panel
from fvkfem.validation.runner import CheckResult
from fvkfem.workflow import mesh as wmesh
from fvkfem.workflow.analyse import (analyse_state, contact_profiles, contact_slopes,
                                     contact_tensions)
from fvkfem.workflow.problem import initial_state, make_problem
from fvkfem.workflow.reference import reference_predictions

__all__ = ["MeshScene", "scene_case", "measure", "check_mesh_tolerance", "QUANTITIES"]

R_DROP = 1e-3
GAMMA = 0.072
NU = 0.3
#: the compared quantities: name -> summary key
QUANTITIES = {"T_I": "T_I", "T_O": "T_O", "w0": "center_deflection", "phi": "phi"}


@dataclass(frozen=True)
class MeshScene:
    """A taut centred drop (module docstring)."""

    name: str
    gamma_tilde: float
    theta_deg: float
    eps_inv: float
    tau_bar: float
    outer: str = "load"
    slope: str = "free"
    rho: float = 8.0


def scene_case(s: MeshScene, element: str, tolerance: float,
               refinement: float = 1.0) -> dict[str, Any]:
    """The case file (as a dict) a user would write for scene ``s``."""
    Y = GAMMA / s.gamma_tilde
    B = GAMMA * R_DROP ** 2 / s.eps_inv
    t = math.sqrt(12.0 * (1.0 - NU ** 2) * B / Y)
    S = (GAMMA ** 2 * Y * math.sin(math.radians(s.theta_deg)) ** 2) ** (1.0 / 3.0)
    T = s.tau_bar * S
    outer = ({"type": "clamped", "pretension": T} if s.outer == "clamped" else
             {"type": "load", "tension": T})
    return {"name": "mesh_tolerance",
            "sheet": {"radius": s.rho * R_DROP, "thickness": t, "young_modulus": Y / t,
                      "poisson_ratio": NU},
            "drops": [{"radius": R_DROP, "center": [0.0, 0.0], "surface_tension": GAMMA,
                       "contact_angle": s.theta_deg}],
            "boundary": {"outer": outer, "slope": s.slope},
            "discretization": {"element": element, "refinement": refinement,
                               "tolerance": tolerance, "sector": "none"},
            "model": {"axisymmetric": False, "stability": False},
            "output": {"fields": False, "pictures": False}}


def _exact_on(pf: dict, wet_mask: np.ndarray, sol, L: float, Y: float) -> dict:
    """The 1D fields (slope, N_rr) at the quadrature radii of ``pf``, wet / dry side."""
    r1 = np.asarray(sol.r) / L
    k = int(np.argmin(np.abs(r1 - 1.0)))
    at_R = np.nonzero(np.abs(r1 - r1[k]) <= 1e-12)[0]      # the duplicated node at R
    lo, hi = slice(0, at_R[0] + 1), slice(at_R[-1], None)
    out = dict(pf)
    for key, arr, scale in (("slope", np.asarray(sol.dw), 1.0),
                            ("sigma_rr", np.asarray(sol.N_rr), 1.0 / Y)):
        inside = np.interp(pf["r"], r1[lo], arr[lo]) * scale
        outside = np.interp(pf["r"], r1[hi], arr[hi]) * scale
        out[key] = np.where(wet_mask[:, None], inside, outside)
    return out


def _contact_values(pf: dict, wet: np.ndarray, dry: np.ndarray, scene: Scene, T_guess: float,
                    ell_I: float, ell_O: float) -> tuple[float, float, float]:
    """T_I, T_O [N/m] and phi of a drop at the origin, by the analysis' own procedure
    (:func:`fvkfem.workflow.analyse.contact_profiles`, ``contact_tensions``,
    ``contact_slopes``) with the slope windows of the given ℓ_I, ℓ_O."""
    R, R_out = 1.0, scene.outer_radius_nd
    ell = math.sqrt(scene.B / max(T_guess, 1e-300)) / scene.length_scale
    p_wet, p_dry = contact_profiles(pf, wet, dry, R, R_out)
    T_I, T_O = contact_tensions(p_wet, p_dry, R, ell)
    sw, _, sd, _ = contact_slopes(p_wet, p_dry, R, R_out, ell_I, ell_O)
    return T_I * scene.Y, T_O * scene.Y, math.atan(sw) - math.atan(sd)


def measure(s: MeshScene, element: str, tolerance: float, *,
            spec: Optional[MeshSpec] = None, refinement: float = 1.0,
            label: str = "") -> dict[str, Any]:
    """One 2D run of scene ``s`` (the default mesh of ``tolerance``, or ``spec``):
    discretisation errors (signed, relative), definition offsets, DOFs and times."""
    scene = Scene.from_case(parse_case(scene_case(s, element, tolerance, refinement)))
    ctx = SolverContext()
    ref = reference_predictions(scene, ctx, fourier=False)
    ax = ref.theory["axisym_fvk"]
    mp = wmesh.plan(scene, ref)
    spec = mp.spec if spec is None else spec
    t0 = time.perf_counter()
    bundle = build_mesh(mp.geometry, spec, length_scale=scene.length_scale, cache=False)
    t1 = time.perf_counter()
    P = make_problem(scene, bundle, ctx)
    x = initial_state(P, scene, lambda: ref.axisym)
    res = equilibrium(P, x, ctx)
    t2 = time.perf_counter()
    summ = analyse_state(P, res.x, scene, ref, bundle).summary
    # the analysis' measurement, replicated on the 2D state and on the exact 1D fields
    q = P.quadrature_fields(res.x)
    pf = polar_fields(q, (0.0, 0.0))
    wet = np.asarray(bundle.contact_lines[0].wet)
    mask = np.zeros(bundle.nelements, dtype=bool)
    mask[wet] = True
    dry = np.nonzero(~mask)[0]
    L = scene.length_scale
    T_guess = ref.drops[0].theory.get("T_I") or scene.outer_tension
    ell_I = math.sqrt(scene.B / summ["T_I"]) / L
    ell_O = math.sqrt(scene.B / summ["T_O"]) / L
    fe = _contact_values(pf, wet, dry, scene, T_guess, ell_I, ell_O)
    exact = _contact_values(_exact_on(pf, mask, ref.axisym, L, scene.Y), wet, dry, scene,
                            T_guess, ell_I, ell_O)
    for name, a, b in zip(("T_I", "T_O", "phi"), fe, (summ["T_I"], summ["T_O"], summ["phi"])):
        if not abs(a - b) <= 1e-9 * abs(b):
            raise RuntimeError(f"the replicated measurement of {name} ({a!r}) differs from "
                               f"the analysis' ({b!r}): update checks_mesh._contact_values")
    ref_vals = {"T_I": ax["T_I"], "T_O": ax["T_O"], "phi": ax["phi_fit"]}
    row: dict[str, Any] = {"scene": s.name, "element": element, "tolerance": tolerance,
                           "label": label, "vertices": bundle.nvertices, "dofs": int(P.n),
                           "newton": res.iterations, "mesh_s": t1 - t0,
                           "solve_s": t2 - t1, "time_s": t2 - t0}
    for name, v_fe, v_ex in zip(("T_I", "T_O", "phi"), fe, exact):
        row[f"e_{name}"] = (v_fe - v_ex) / abs(ref_vals[name])
        row[f"offset_{name}"] = (v_ex - ref_vals[name]) / abs(ref_vals[name])
    row["e_w0"] = (summ["center_deflection"] - ax["center_deflection"]) / \
        abs(ax["center_deflection"])
    # phi is one of the tolerance's quantities only where the analysis' slope windows
    # 8..24 l* fit on both sides (profiles.outer_slope caps them otherwise: "phi less
    # accurate", a measurement no mesh fixes)
    row["phi_capped"] = bool(24 * ell_I > 0.25 * 1.0 or
                             24 * ell_O > 0.25 * (scene.outer_radius_nd - 1.0))
    row["worst"] = max(abs(row[f"e_{k}"]) for k in QUANTITIES
                       if not (k == "phi" and row["phi_capped"]))
    return row


def planned_dofs(s: MeshScene, element: str, tolerance: float) -> int:
    """DOFs of the default mesh of ``tolerance`` for scene ``s``, from the mesh estimate
    (:func:`fvkfem.geometry.estimate`, what the pipeline's memory guard uses)."""
    scene = Scene.from_case(parse_case(scene_case(s, element, tolerance)))
    mp = wmesh.plan(scene, reference_predictions(scene, SolverContext(), fourier=False))
    return int(estimate(mp.geometry, mp.spec).dofs(w=element))


def _tolerance(params: dict, key: str, element: str, default: float = 1e-3) -> float:
    """A tolerance parameter: one number, or one per element."""
    v = params.get(key, default)
    return float(v[element] if isinstance(v, dict) else v)


# ----------------------------------------------------------------------------- specs
def _ell_star(s: MeshScene) -> float:
    """l*/R of the scene from its 1D solution (via the pipeline's reference phase)."""
    scene = Scene.from_case(parse_case(scene_case(s, "morley", 1e-3)))
    ref = reference_predictions(scene, SolverContext(), fourier=False)
    return ref.theory["axisym_fvk"]["ell_star"] / scene.length_scale


def feature_spec(s: MeshScene, element: str, tolerance: float, *, n_theta: int | None = None,
                 h0: float | None = None, growth: float | None = None,
                 h_iso: float | None = None) -> MeshSpec:
    """The tolerance's default spec of scene ``s`` with one feature changed: the layers'
    ``n_theta``, first layer ``h0`` (units of l*) or ``growth``; or (isotropic elements)
    the contact-line size ``h_iso`` (units of l*) or the tangential cap via ``n_theta``."""
    scene = Scene.from_case(parse_case(scene_case(s, element, tolerance)))
    ref = reference_predictions(scene, SolverContext(), fourier=False)
    spec = wmesh.plan(scene, ref).spec
    ell = ref.theory["axisym_fvk"]["ell_star"] / scene.length_scale
    if spec.layers:
        lay = spec.layers[0]
        n = n_theta or lay.n_theta
        q = growth or lay.growth
        h = (h0 * ell) if h0 is not None else lay.h0
        m = layer_count(h, 2 * math.pi / n, q)
        new = Layers(lay.center, lay.radius, n, h, q, m, m)
        fitted, _ = fit_layers(geometry_from_scene(scene), (new,))
        return replace(spec, layers=fitted + spec.layers[1:])
    rule = contact_rule(element, tolerance)
    hc = (h_iso * ell) if h_iso is not None else rule.h_over_ell * ell
    ht = 2 * math.pi / n_theta if n_theta else rule.h_t_over_R
    return replace(spec, h_contact=min(hc, ht, spec.h_far))


# ----------------------------------------------------------------------------- the check
def _scenes(params: dict, key: str) -> list[MeshScene]:
    return [MeshScene(name, **kw) for name, kw in params[key].items()]


#: the swept features that set the size across the contact line (capped by the window)
ACROSS = ("h0", "h_iso")
#: the largest discretization.tolerance a case may ask for (the schema's bound)
TOLERANCE_MAX = float(next(m.le for m in Discretization.model_fields["tolerance"].metadata
                           if hasattr(m, "le")))


def _refit(rows: list[dict], base: dict, x_of, p: float) -> float:
    """Largest (|e| - |e_base|) / x^p over the rows and quantities (>= 0)."""
    c = 0.0
    for r in rows:
        x = x_of(r)
        for k in QUANTITIES:
            excess = abs(r[f"e_{k}"]) - abs(base[f"e_{k}"])
            c = max(c, excess / x ** p)
    return c


def _calibrate(params: dict, quick: bool) -> tuple[list[dict], list[dict], bool]:
    """Sweeps per element on the calibration scenes; (rows, re-fitted terms, ok)."""
    scenes = _scenes(params, "calibration_scenes")
    sweeps = params["sweeps_quick" if quick else "sweeps"]
    rows, fits, ok = [], [], True
    for element, sw in sweeps.items():
        tol = _tolerance(params, "calibration_tolerance", element)
        model = MODELS[element]
        # the largest size across the contact line that the sizing makes at any tolerance
        # a case may ask for (in l*): the window cap of ContactRule.across at the schema's
        # largest tolerance; across-sweeps beyond it measure a mesh the sizing never builds
        rule = contact_rule(element, TOLERANCE_MAX)
        for s in scenes[: 1 if quick else None]:
            base = measure(s, element, tol, label="base")
            base["beyond_window_cap"] = False
            rows.append(base)
            ell = _ell_star(s)
            x_cap = rule.window_cap(ell, 1.0) / ell
            for feature, values in sw.items():
                frows = []
                for v in values:
                    kw = {feature: v}
                    r = measure(s, element, tol, spec=feature_spec(s, element, tol, **kw),
                                label=f"{feature}={v:g}")
                    r["x"] = (2 * math.pi / v) if feature == "n_theta" else float(v)
                    r["beyond_window_cap"] = feature in ACROSS and r["x"] > x_cap
                    rows.append(r)
                    frows.append(r)
                term = {"n_theta": model.tangential,
                        "h0": model.radial, "h_iso": model.isotropic}.get(feature)
                if term is None:
                    continue
                used = [r for r in frows if not r["beyond_window_cap"]]
                c = _refit(used, base, lambda r: r["x"], term.p) if used else math.nan
                good = bool(used) and c <= term.C
                ok &= good
                fits.append({"element": element, "scene": s.name, "term": feature,
                             "p": term.p, "C stated": term.C, "C re-fitted": c,
                             "conservative": good, "l*/R": ell,
                             "levels used": ", ".join(f"{r['x']:.3g}" for r in used) or "none",
                             "beyond the window cap (not used)":
                                 ", ".join(f"{r['x']:.3g} (worst {r['worst']:.2e})"
                                           for r in frows if r["beyond_window_cap"])
                                 + (f" > {x_cap:.2f}" if len(used) < len(frows) else "")})
    return rows, fits, ok


def _plot(path: Path, rows: list[dict], title: str) -> Path:
    series = []
    styles = {"morley": "o-", "hhj": "s--", "argyris": "^:"}
    for element in sorted({r["element"] for r in rows}):
        rs = sorted((r for r in rows if r["element"] == element), key=lambda r: r["dofs"])
        series.append({"label": element, "dofs": [r["dofs"] for r in rs],
                       "time": [r["time_s"] for r in rs],
                       "err": [max(r["worst"], 1e-12) for r in rs],
                       "style": styles.get(element, "o-")})
    return _two_panel(path, series, "largest discretisation error (T_I, T_O, w(0), phi)",
                      title)


def check_mesh_tolerance(case, quick: bool, figdir: Path) -> CheckResult:
    """Calibration, verification and cost of the tolerance-driven meshes (module
    docstring). Pass: every re-fitted constant within the stated one, and every
    verification error within its tolerance (``tolerance``: one, or one per element;
    runs whose estimated peak memory exceeds ``max_memory_gb`` are skipped and listed)."""
    params = dict(case.params or {})
    elements = list(params.get("elements", ["morley", "hhj", "argyris"]))
    max_gb = float(params.get("max_memory_gb", 4.0))
    skipped: list[dict] = []
    with tempfile.TemporaryDirectory(prefix="fvkfem_val_") as tmp, \
            private_mesh_cache(Path(tmp) / "meshes"):
        calib_rows, fits, calib_ok = _calibrate(params, quick)
        ver_scenes = _scenes(params, "verification_scenes_quick" if quick and
                             "verification_scenes_quick" in params else "verification_scenes")
        ver = []
        for s in ver_scenes:
            for el in elements:
                tol = _tolerance(params, "tolerance", el)
                n = planned_dofs(s, el, tol)
                gb = memory_estimate(n, el) / 1e9
                if gb > max_gb:      # beyond the memory budget: said, not hidden
                    skipped.append({"scene": s.name, "element": el, "tolerance": tol,
                                    "estimated dofs": n, "estimated GB": gb,
                                    "max_memory_gb": max_gb})
                    continue
                ver.append(measure(s, el, tol, label="verification"))
        cost_scene = _scenes(params, "cost_scene")[0]
        cost = [measure(cost_scene, el, t, label=f"tolerance {t:g}") for el in elements
                for t in params.get("cost_tolerances_quick" if quick else "cost_tolerances",
                                    [1e-2, 3e-3, 1e-3])]
    ver_ok = bool(ver) and all(r["worst"] <= r["tolerance"] for r in ver)
    fig = _plot(Path(figdir) / f"{case.name}.png", cost,
                f"{cost_scene.name}: default meshes at tolerances "
                f"{params.get('cost_tolerances', [1e-2, 3e-3, 1e-3])}")
    worst = max(ver, key=lambda r: r["worst"] / r["tolerance"])
    summary = (f"verification: worst discretisation error {worst['worst']:.2e} at tolerance "
               f"{worst['tolerance']:g} ({worst['element']}, {worst['scene']}) over "
               f"{len(ver)} runs ({len(skipped)} skipped above {max_gb:g} GB estimated); calibration: {sum(f['conservative'] for f in fits)}/{len(fits)} "
               "re-fitted constants within the stated ones")

    def tab(rows: list[dict]) -> list[dict]:
        keep = ("scene", "element", "tolerance", "label", "dofs", "newton", "time_s",
                "e_T_I", "e_T_O", "e_w0", "e_phi", "phi_capped", "offset_T_I", "offset_T_O",
                "offset_phi", "worst", "beyond_window_cap")
        return [{k: r[k] for k in keep if k in r} for r in rows]
    return CheckResult(calib_ok and ver_ok, summary,
                       tables=[("verification (default mesh at the tolerance)", tab(ver)),
                               ("verification runs skipped (estimated DOFs)", skipped),
                               ("cost (one scene, several tolerances)", tab(cost)),
                               ("calibration: re-fitted constants", fits),
                               ("calibration runs", tab(calib_rows))],
                       figures=[fig],
                       measured={"verification": ver, "skipped": skipped, "cost": cost, "fits": fits,
                                 "calibration": calib_rows, "models":
                                     {k: asdict(v) for k, v in MODELS.items()},
                                 "shares": SHARES})
