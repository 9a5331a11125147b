"""The analysis phase: the summary quantities of a converged 2D state, in SI units.

Per drop (each about its own centre, :func:`analyse_drop`): T_I, T_O, φ and the radial
profiles (:mod:`fvkfem.analysis.profiles`: angle averages over the quadrature points,
wet and dry sides kept apart, the wet side being that drop's wet region of the mesh
bundle and the dry side every element outside all drops), the hoop-stress relaxation in
the drop's predicted tension-field zone, the stress-based extent, and the wrinkle number,
amplitude and extent (:mod:`fvkfem.analysis.wrinkles`: azimuthal Fourier modes of w on
circles about the drop's centre over its own zone, :func:`fvkfem.analysis.measure.sampling_annulus`).
An annulus (or a plate) is analysed about the sheet's centre.

Where the reference is the 2D tension field of the scene (several drops, an off-centre
drop: ``ref.tension_field_2d``), each drop is also measured against it
(:func:`tension_field_comparison`): the hoop stress inside that drop's tension-field
wrinkled zone, and the zone's extent per angular window, stress-based and
amplitude-based, and its outer edge read from the taut field beyond it, of the FvK state
and of the tension field alike, where that reading is valid (``OUTER_FIELD_VALID``)
(:mod:`fvkfem.analysis.zones`), with ``errors.vs_tension_field_2d``.

The summary's top-level keys are the first drop's values (the contract); ``drops``
holds every drop's. On a cyclic sector, points are rotated into the sector before
sampling (w is invariant under the sector rotation), so the full sheet is reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fvkfem.analysis.measure import sampling_annulus
from fvkfem.analysis.profiles import binned_profile, one_sided_value, outer_slope, polar_fields
from fvkfem.analysis.resolution import amplitude_error, elements_per_wavelength
from fvkfem.analysis.sampling import state_sampler
from fvkfem.analysis.tension_field import stress_extent
from fvkfem.analysis.wrinkles import AzimuthalSpectrum, analyse_wrinkles, azimuthal_spectrum
from fvkfem.analysis.zones import (DiscObstacle, PolarZone, amplitude_extent_windows, hoop_in_zone,
                                   outer_field_extent_windows, stress_extent_windows,
                                   window_centres, window_room)
from fvkfem.case.scene import Scene
from fvkfem.fem import FvKProblem
from fvkfem.geometry import MeshBundle

from .reference import Reference
from .tft_mesh import cm_number

#: keys of a drop's analysis that the summary repeats at the top level (first drop)
TOP_LEVEL = ("T_I", "T_O", "phi", "phi_method", "phi_force_balance", "hoop_stress",
             "stress_extent", "wrinkles", "errors", "tension_field_2d")


@dataclass
class Analysis:
    """The measured state: the summary entries, the radial profiles (SI) and the
    azimuthal spectrum of the first drop (for the pictures)."""

    summary: dict[str, Any]
    profiles: dict[str, np.ndarray] = field(default_factory=dict)
    spectrum: AzimuthalSpectrum | None = None
    diagnostics: list[str] = field(default_factory=list)


def analyse_state(problem: FvKProblem, x: np.ndarray, scene: Scene, ref: Reference,
                  bundle: MeshBundle) -> Analysis:
    """Measure the state ``x``: every drop (or the annulus / plate) and the centre."""
    L = scene.length_scale
    wfun = state_sampler(problem, x)
    q = problem.quadrature_fields(x)
    out: dict[str, Any] = {"state_validity": state_validity(q)}
    diags: list[str] = []
    if scene.is_annulus:  # no material at the centre
        out["center_deflection"] = None
        diags.append("center_deflection: null for an annulus (the centre is in the hole)")
    else:
        c = scene.drop_center(0)   # the top-level keys are the first drop's (each drop: drops[k])
        out["center_deflection"] = float(wfun(np.array([[c[0]], [c[1]]]))[0]) * L
    if scene.has_drops:
        wet_all = np.zeros(problem.mesh.t.shape[1], dtype=bool)
        for cl in bundle.contact_lines:
            wet_all[cl.wet] = True
        dry = np.nonzero(~wet_all)[0]
        results = [analyse_drop(problem, x, scene, ref, k, q, wfun, bundle.contact_lines[k].wet,
                                dry) for k in range(scene.n_drops)]
        first = results[0]
        out.update({k: first.summary[k] for k in TOP_LEVEL if k in first.summary})
        out["drops"] = [r.summary for r in results]
        profiles = dict(first.profiles)
        for k, r in enumerate(results[1:], start=2):
            profiles.update({f"{name}_drop{k}": v for name, v in r.profiles.items()})
        diags += [d for r in results for d in r.diagnostics]
        return Analysis(out, profiles, first.spectrum, diags)
    res = analyse_sheet(problem, x, scene, ref, q, wfun)
    out.update({k: res.summary[k] for k in TOP_LEVEL if k in res.summary})
    return Analysis(out, res.profiles, res.spectrum, diags + res.diagnostics)


def state_validity(q: dict) -> dict[str, float]:
    """The largest slope |grad w| and the largest principal membrane strain of a state
    (quadrature points): what the small-slope, small-strain FvK model assumes small."""
    g = np.asarray(q["grad_w"])
    e = np.asarray(q["eps"])
    a, b, c = e[0, 0], e[1, 1], 0.5 * (e[0, 1] + e[1, 0])
    e1 = 0.5 * (a + b) + np.hypot(0.5 * (a - b), c)
    e2 = 0.5 * (a + b) - np.hypot(0.5 * (a - b), c)
    return {"max_slope": float(np.max(np.hypot(g[0], g[1]))),
            "max_strain": float(max(np.max(np.abs(e1)), np.max(np.abs(e2))))}


def contact_profiles(pf: dict, wet: np.ndarray, dry: np.ndarray, R: float, R_out: float):
    """The wet (r < R) and dry (r > R) angle-binned profiles of a drop at the origin of
    ``pf`` (problem units): fine bins over the quarter radius on each side of the contact
    line, coarser ones beyond — the bins every contact-line measurement uses."""
    e_wet = np.r_[np.linspace(0.02, R - 0.25 * R, 30)[:-1], np.linspace(R - 0.25 * R, R, 60)]
    e_dry = np.r_[np.linspace(R, R + 0.25 * R, 60), np.linspace(R + 0.25 * R, R_out, 80)[1:]]
    return binned_profile(pf, wet, e_wet), binned_profile(pf, dry, e_dry)


def contact_tensions(p_wet, p_dry, R: float, ell: float) -> tuple[float, float]:
    """T_I, T_O (problem units): σ_rr extrapolated one-sidedly to r = R from each side,
    over a window of max(4 h_c, 0.02), h_c = max(ℓ/2, 2e-3) (ℓ the bending length)."""
    win = max(4 * max(ell / 2, 2e-3), 0.02)
    return (one_sided_value(p_wet, "sigma_rr", R, win),
            one_sided_value(p_dry, "sigma_rr", R, win))


def contact_slopes(p_wet, p_dry, R: float, R_out: float, ell_I: float, ell_O: float):
    """(wet slope, its note, dry slope, its note) at r = R: the outer solutions' slopes
    fitted at 8..24 ℓ from the contact line on each side (outside the bending layers)."""
    sw, nw = outer_slope(p_wet, R, ell_I, -1, R)
    sd, nd = outer_slope(p_dry, R, ell_O, +1, R_out - R)
    return sw, nw, sd, nd


def analyse_drop(problem: FvKProblem, x: np.ndarray, scene: Scene, ref: Reference, k: int,
                 q: dict, wfun, wet: np.ndarray, dry: np.ndarray) -> Analysis:
    """One drop, about its own centre (module docstring)."""
    L, Y = scene.length_scale, scene.Y
    d, dn = scene.drops[k], scene.drops_nd[k]
    center, R = dn.center, dn.radius
    R_out = scene.outer_radius_nd
    pf = polar_fields(q, center)
    w0 = float(wfun(np.array([[center[0]], [center[1]]]))[0])
    out: dict[str, Any] = {"index": k, "center": list(d.center), "radius": d.radius,
                           "center_deflection": w0 * L}
    diags: list[str] = []
    dref = ref.drops[k]
    T_guess = dref.theory.get("T_I") or scene.outer_tension
    # the bending modulus of the analysed state (a path may stop below the scene's)
    B = float(problem.D) * Y * L * L
    ell = math.sqrt(B / max(T_guess, 1e-300)) / L
    p_wet, p_dry = contact_profiles(pf, wet, dry, R, R_out)
    T_I, T_O = (v * Y for v in contact_tensions(p_wet, p_dry, R, ell))
    out["T_I"], out["T_O"] = T_I, T_O
    ell_I = math.sqrt(B / max(T_I, 1e-300)) / L
    ell_O = math.sqrt(B / max(T_O, 1e-300)) / L
    sw, nw, sd, nd = contact_slopes(p_wet, p_dry, R, R_out, ell_I, ell_O)
    for n in (nw, nd):
        if n:
            diags.append(n if scene.n_drops == 1 else f"drops[{k}]: {n}")
    out["phi"] = (math.atan(sw) - math.atan(sd)) if np.isfinite(sw) and np.isfinite(sd) else None
    out["phi_method"] = ("angle-averaged slope on each side sampled at 8..24 l* from the "
                         "contact line (outside the bending layer), quadratic fit "
                         "extrapolated to r = R; phi = atan(wet) - atan(dry)")
    out["phi_force_balance"] = math.atan(d.gamma * math.sin(math.radians(d.contact_angle))
                                         / T_I)
    profiles = dict(r_wet=p_wet.r * L, srr_wet=p_wet.sigma_rr * Y, stt_wet=p_wet.sigma_tt * Y,
                    w_wet=p_wet.w * L, r_dry=p_dry.r * L, srr_dry=p_dry.sigma_rr * Y,
                    stt_dry=p_dry.sigma_tt * Y, w_dry=p_dry.w * L)
    exclude = (R - 6 * ell, R + 6 * ell)
    axisym = ref.axisym if scene.n_drops == 1 else None
    out["hoop_stress"] = hoop_residual([p_wet, p_dry], ref.zone(k), axisym, scene, exclude)
    out["stress_extent"] = _si_extent(stress_extent(p_dry.r, p_dry.sigma_rr, p_dry.sigma_tt,
                                                    R_out), L)
    wr, spec, wdiags, wprof = _wrinkles(wfun, scene, ref, k, [exclude], w0,
                                        m_min=_min_wrinkle_number(problem, scene, ref, k))
    out["wrinkles"] = wr
    profiles.update(wprof)
    diags += wdiags
    note = _amplitude_resolution(wr, problem, scene, center)
    if note:
        diags.append(note if scene.n_drops == 1 else f"drops[{k}]: {note}")
    out["errors"] = _errors(out, dref.theory, ref.theory.get("axisym_fvk") if k == 0 else None,
                            None)
    out["reference"] = drop_reference_summary(scene, ref, k)
    if ref.tension_field_2d is not None:
        own = np.r_[np.asarray(wet, dtype=np.int64), np.asarray(dry, dtype=np.int64)]
        cmp_ = tension_field_comparison(q, wfun, scene, ref, k, own, ell_I)
        if cmp_ is not None:
            out["tension_field_2d"] = cmp_
            out["errors"]["vs_tension_field_2d"] = _errors_tft(out, cmp_,
                                                               ref.tension_field_2d["drops"][k])
    return Analysis(out, profiles, spec, diags)


def drop_reference_summary(scene: Scene, ref: Reference, k: int) -> dict[str, Any]:
    """What drop ``k`` is measured against (SI): the wrinkled zone that sets its sampling
    annulus and where it came from, the isolated-drop theory's T_I, T_O, phi (the
    leading-order TFT of the same drop alone on the same sheet), and the 2D tension
    field's where it is the reference."""
    L = scene.length_scale
    dref = ref.drops[k]
    th = dref.theory or {}
    out: dict[str, Any] = {
        "zone": None if dref.L_I is None else {"L_I": dref.L_I * L, "L_O": dref.L_O * L},
        "zone_source": dref.zone_source,
        "isolated_drop": {key: th.get(key) for key in ("T_I", "T_O", "phi", "L_I", "L_O",
                                                          "tau_bar_inf", "wrinkled")
                          if key in th} or None,
        "isolated_drop_source": "fvkfem.theory.finite_size.predict (this drop alone on "
                                "the same sheet; drop-drop interaction not in it)"}
    if ref.tension_field_2d is not None:
        t = ref.tension_field_2d["drops"][k]
        out["tension_field_2d"] = {key: t.get(key) for key in ("T_I", "T_O", "phi")}
        z = t.get("wrinkled_zone")
        out["tension_field_2d"]["L_I"] = z["L_I"] if z else None
        out["tension_field_2d"]["L_O"] = z["L_O"] if z else None
    return out


#: the outer-field reading (:func:`fvkfem.analysis.zones.outer_field_extent_windows`)
#: stands for the zone's edge in a window where, applied to the tension field's own
#: stresses, it gives the tension field's edge there within this (relative): where the
#: taut field beyond the zone is close enough to Lamé's (decided from the reference alone)
OUTER_FIELD_VALID = 0.03


def _outer_field_windows(q: dict, scene: Scene, ref: Reference, k: int, zone: PolarZone,
                         t_hi: np.ndarray, elements: np.ndarray, ell: float) -> dict | None:
    """Drop ``k``'s outer-field reading per window, of the FvK state and of the tension
    field, and the windows where it is valid (``OUTER_FIELD_VALID``); problem units."""
    st = ref.tension_field_state
    tq = getattr(st, "quadrature", None)
    if tq is None:
        return None
    L = scene.length_scale
    others: list[Any] = []
    for j, d in enumerate(ref.tension_field_2d["drops"]):
        if j == k:
            continue
        z = PolarZone.from_tension_field(d, L)
        if z is not None:
            others.append(z)
        dn = scene.drops_nd[j]
        others.append(DiscObstacle(tuple(dn.center), dn.radius + 6.0 * ell))
    if scene.is_annulus and scene.inner_radius_nd:
        others.append(DiscObstacle((0.0, 0.0), float(scene.inner_radius_nd)))
    n = t_hi.size
    room = window_room(zone.center, scene.outer_radius_nd, others, n=n,
                       step=scene.drops_nd[k].radius / 100.0)
    R = scene.drops_nd[k].radius
    finite = room[np.isfinite(room)]
    if finite.size == 0:
        return None
    edges = np.arange(0.25 * R, float(finite.max()), R / 40.0)
    fvk, misfit = outer_field_extent_windows(q, zone.center, edges, t_hi, room, n=n,
                                             elements=elements)
    tft, tft_misfit = outer_field_extent_windows(tq, zone.center, edges, t_hi, room, n=n)
    with np.errstate(invalid="ignore"):
        valid = np.isfinite(tft) & (np.abs(tft / t_hi - 1.0) <= OUTER_FIELD_VALID)
    return {"fvk": fvk, "tft": tft, "valid": valid, "room": room, "misfit": misfit,
            "tft_misfit": tft_misfit}


def tension_field_comparison(q: dict, wfun, scene: Scene, ref: Reference, k: int,
                             elements: np.ndarray, ell: float) -> dict | None:
    """Drop ``k`` of the state against its 2D tension-field zone (module docstring):
    hoop stress inside the zone, extents per angular window (stress- and amplitude-based,
    the outer-field reading, and the tension field's), SI."""
    L = scene.length_scale
    zone = PolarZone.from_tension_field(ref.tension_field_2d["drops"][k], L)
    if zone is None:
        return None
    R = scene.drops_nd[k].radius
    S = scene.stress_scale / scene.Y
    hoop = hoop_in_zone(q, zone, R, 6.0 * ell, S)
    r_lo, r_hi = sampling_annulus(scene, *zone.mean_extent, index=k)
    room = scene.outer_radius_nd - math.hypot(*zone.center)
    edges = np.arange(0.25 * R, min(1.5 * float(np.max(zone.L_O)), 0.98 * room), R / 40.0)
    s_lo, s_hi = stress_extent_windows(q, zone.center, R, edges, exclude=6.0 * ell,
                                       elements=elements)
    radii = np.linspace(r_lo, min(r_hi, 0.97 * room), 80)
    try:
        a_lo, a_hi, _ = amplitude_extent_windows(wfun, zone.center, radii)
    except ValueError:          # a grid point off the sheet (polygonal edge): no reading
        a_lo = a_hi = np.full(s_lo.shape, np.nan)
    t_lo, t_hi = zone.windows(s_lo.size)
    of = _outer_field_windows(q, scene, ref, k, zone, t_hi, elements, ell)

    def si(v, mask=None):
        return [None if x is None or (mask is not None and not mask[i]) else x * L
                for i, x in enumerate(_finite(v))]
    windows: dict[str, Any] = {"angle": window_centres(s_lo.size).tolist(),
                               "tension_field": {"L_I": si(t_lo), "L_O": si(t_hi)},
                               "stress": {"L_I": si(s_lo), "L_O": si(s_hi)},
                               "amplitude": {"L_I": si(a_lo), "L_O": si(a_hi)}}
    if of is not None:
        windows["outer_field"] = {
            "L_O": si(of["fvk"], of["valid"]), "tension_field_L_O": si(of["tft"], of["valid"]),
            "all": {"L_O": si(of["fvk"]), "tension_field_L_O": si(of["tft"]),
                    "room": si(of["room"]),
                    "misfit": _finite(of["misfit"]),
                    "tension_field_misfit": _finite(of["tft_misfit"])},
            "valid": [bool(v) for v in of["valid"]],
            "definition": "per window: sigma_tt = A - B/r^2 fitted to the window's "
                          "bin-averaged hoop stress on r in [(L_TFT + rho)/2, 0.98 rho] "
                          "(L_TFT the tension field's window mean edge, rho the room to the "
                          "sheet's edge, another drop's zone or wet disc, or the hole), read "
                          "as (B/A)^(1/2); of "
                          "the FvK state (L_O) and of the tension field's own stresses "
                          "(tension_field_L_O); valid (kept in L_O, tension_field_L_O) "
                          f"where the latter is within {OUTER_FIELD_VALID:g} of L_TFT"}
    return {"hoop": None if hoop is None else {**hoop, "S": scene.stress_scale},
            "windows": windows,
            "definition": "per angular window of 20 deg about the drop centre: tension "
                          "field = mean of its per-direction zone (e2 + nu e1 < 0); stress "
                          "= interval around R where the window's bin-averaged sigma_tt < 0 "
                          "(bending layer R +- 6 l* excluded); amplitude = interval around "
                          "the peak of the window's rms of w minus its linear trend in "
                          "theta, >= 0.1 x its peak; outer_field = the hoop-stress zero of "
                          "the taut field beyond the zone (see its definition)"}


def _finite(v: np.ndarray) -> list[float | None]:
    return [None if not np.isfinite(x) else float(x) for x in v]


def _window_error(meas: list, ref: list) -> tuple[float | None, float | None, int]:
    """(relative error of the means, mean |relative error|, windows) over the windows
    where both are measured."""
    pairs = [(m, r) for m, r in zip(meas, ref) if m is not None and r is not None and r > 0]
    if not pairs:
        return None, None, 0
    m, r = np.array(pairs).T
    return float(m.mean() / r.mean() - 1.0), float(np.mean(np.abs(m / r - 1.0))), len(pairs)


def _errors_tft(out: dict, cmp_: dict, tft: dict) -> dict:
    """``errors.vs_tension_field_2d`` of a drop (relative; hoop: its value, TFT has 0)."""
    w = cmp_["windows"]
    e: dict[str, Any] = {"T_I": _rel(out.get("T_I"), tft.get("T_I")),
                         "T_O": _rel(out.get("T_O"), tft.get("T_O")),
                         "phi": _rel(out.get("phi"), tft.get("phi"))}
    for kind in ("stress", "amplitude"):
        for b in ("L_I", "L_O"):
            mean, absmean, n = _window_error(w[kind][b], w["tension_field"][b])
            e[f"{b}_{kind}"] = mean
            e[f"{b}_{kind}_mean_abs"] = absmean
            e[f"{b}_{kind}_windows"] = n
    wr = out.get("wrinkles") or {}
    zone = tft.get("wrinkled_zone") or {}
    of = w.get("outer_field")
    if of is not None:
        mean, absmean, n = _window_error(of["L_O"], of["tension_field_L_O"])
        e["L_O_outer_field"], e["L_O_outer_field_mean_abs"] = mean, absmean
        e["L_O_outer_field_windows"] = n
    e["L_I_circles"] = _rel(wr.get("L_I"), zone.get("L_I"))
    e["L_O_circles"] = _rel(wr.get("L_O"), zone.get("L_O"))
    e["hoop_mean_over_S"] = (cmp_.get("hoop") or {}).get("mean_over_S")
    e["source"] = ("2D tension-field solution of the same scene (relaxed membrane, no "
                   "bending: the eps -> 0 limit; fvkfem.workflow.tension_field), in the "
                   "reference phase; extents compared per 20-deg window about the drop "
                   "centre (tension_field_2d.windows), hoop_mean_over_S is the FvK value "
                   "in the tension field's zone (TFT: 0); L_O_outer_field: the FvK "
                   "outer-field reading against the same reading of the tension field's "
                   "stresses, over the windows where that reading is valid")
    return e


def analyse_sheet(problem: FvKProblem, x: np.ndarray, scene: Scene, ref: Reference, q: dict,
                  wfun) -> Analysis:
    """An annulus or a plate, about the sheet's centre."""
    L, Y = scene.length_scale, scene.Y
    R_out = scene.outer_radius_nd
    r_in = scene.inner_radius_nd or 0.0
    pf = polar_fields(q, (0.0, 0.0))
    edges = np.linspace(max(r_in, 1e-3), R_out, 120)
    p_all = binned_profile(pf, None, edges)
    profiles = dict(r=p_all.r * L, srr=p_all.sigma_rr * Y, stt=p_all.sigma_tt * Y,
                    w=p_all.w * L)
    out: dict[str, Any] = {"T_I": None, "T_O": None, "phi": None}
    out["hoop_stress"] = hoop_residual([p_all], ref.zone(0), ref.axisym, scene, None)
    out["stress_extent"] = _si_extent(stress_extent(p_all.r, p_all.sigma_rr, p_all.sigma_tt,
                                                    R_out), L)
    w0 = 0.0
    if not scene.is_annulus:
        w0 = float(wfun(np.array([[0.0], [0.0]]))[0])
    wr, spec, diags, wprof = _wrinkles(wfun, scene, ref, 0, [], w0)
    out["wrinkles"] = wr
    profiles.update(wprof)
    note = _amplitude_resolution(wr, problem, scene, (0.0, 0.0))
    if note:
        diags.append(note)
    w_c = None if scene.is_annulus else w0 * L
    out["errors"] = _errors({**out, "center_deflection": w_c}, ref.theory.get("leading_order"),
                            ref.theory.get("axisym_fvk"), ref.theory.get("tension_field"))
    return Analysis(out, profiles, spec, diags)


def _min_wrinkle_number(problem: FvKProblem, scene: Scene, ref: Reference, k: int) -> int:
    """The smallest m counted as a wrinkle about drop ``k``: 2 (m = 1 is a tilt), and with
    a tension-field reference half the zone's wavelength estimate N_CM
    (:func:`fvkfem.workflow.tft_mesh.cm_number`): about one drop the other drops and the
    sheet edge bend the smooth deflection with m = 1, 2, 3, ..., which must not be taken
    for its wrinkles."""
    if ref.tension_field_2d is None:
        return 2
    d = ref.tension_field_2d["drops"][k]
    z = d.get("wrinkled_zone")
    if not z:
        return 2
    L = scene.length_scale
    N = cm_number(float(problem.D), d["T_I"] / scene.Y, scene.drops_nd[k].radius,
                  z["L_I"] / L, z["L_O"] / L)
    return max(3, int(N // 2))


def _wrinkles(wfun, scene: Scene, ref: Reference, k: int, exclude: list, w0: float,
              m_min: int = 2):
    """Wrinkle number (m >= ``m_min``), amplitude and extent about drop ``k`` (SI dict or
    None), the spectrum, diagnostics and the amplitude profiles."""
    L = scene.length_scale
    center = scene.drop_center(k)
    r_lo, r_hi = sampling_annulus(scene, *ref.zone(k), index=k)
    diags: list[str] = []
    for attempt in range(6):  # circles must lie on the sheet (polygonal edges, holes)
        radii = np.linspace(r_lo, r_hi, 60)
        try:
            spec = azimuthal_spectrum(wfun, center, radii, n_theta=1024)
            break
        except ValueError as exc:
            if attempt == 5:
                raise
            diags.append(f"wrinkle analysis: {exc} at r <= {r_hi:.4g} L; outer circle "
                         f"radius reduced by 10 %")
            r_hi = r_lo + 0.9 * (r_hi - r_lo)
    scale = max(float(np.max(np.abs(spec.mean))), abs(w0), 1e-300)
    wr = analyse_wrinkles(spec, exclude=exclude, min_amplitude=1e-4 * scale, m_min=m_min)
    if wr is None:
        return None, spec, diags, {}
    r_peak = float(wr.r[int(np.argmax(wr.amplitude_profile))])
    out = {"number": wr.number, "amplitude": wr.amplitude * L,
           "L_I": wr.L_I * L, "L_O": wr.L_O * L,
           "second_number": wr.second_number, "dominance": wr.dominance,
           "criterion": wr.criterion, "m_min": int(m_min),
           "relative_amplitude": wr.amplitude * wr.number / max(r_peak, 1e-300),
           "relative_amplitude_definition":
               "A N / r at the radius r of the largest amplitude (from the drop's or the "
               "sheet's centre): the slope amplitude of the wrinkles, dimensionless",
           "amplitude_over_mean_deflection": wr.amplitude / scale}
    prof = dict(r_wrinkle=wr.r * L, amplitude=wr.amplitude_profile * L, rms=wr.rms_profile * L)
    return out, spec, diags, prof


#: the expected amplitude error above which a run says so in a diagnostic
AMPLITUDE_ERROR_NOTE = 0.03


def _amplitude_resolution(wr: dict | None, problem: FvKProblem, scene: Scene,
                          center) -> str | None:
    """Add ``elements_per_wavelength`` (of the mesh over the measured wrinkled zone) and
    ``amplitude_error_estimate`` (the element's measured law, or None) to the wrinkle
    result ``wr``; the diagnostic when the estimate exceeds AMPLITUDE_ERROR_NOTE."""
    if wr is None:
        return None
    L = scene.length_scale
    n = elements_per_wavelength(problem.mesh.p, problem.mesh.t, center, wr["L_I"] / L,
                                wr["L_O"] / L, wr["number"])
    element = scene.discretization.element
    est = amplitude_error(element, n)
    wr["elements_per_wavelength"] = n
    wr["amplitude_error_estimate"] = est
    if est is None or abs(est["relative"]) <= AMPLITUDE_ERROR_NOTE:
        return None
    where = "" if est["inside_measured_range"] else ", outside the n it was measured over"
    return (f"wrinkle amplitude: about {100 * est['relative']:+.0f} % discretisation error "
            f"expected at {n:.3g} elements per wavelength ({element}: A(n)/A(inf) - 1 = "
            f"{est['law']} measured on {est['scene']}{where}; {est['source']}); a finer "
            "wrinkle zone (discretization.h_wrinkle or refinement) lowers it")


def hoop_residual(profiles, zone: tuple[float | None, float | None], axisym, scene: Scene,
                  exclude: tuple[float, float] | None) -> dict | None:
    """Angle-averaged hoop stress in the tension-field wrinkled zone, relative to S.

    Tension-field theory has ⟨σ_θθ⟩ = 0 for L_I < r < L_O (``zone``, the theory's);
    a finite-bendability state keeps a residual compression of order B k² (k = m/r the
    wrinkle wavenumber). Reported over the bins inside the zone, the bending layer
    ``exclude`` around the contact line left out: ``mean`` = area-weighted mean of
    ⟨σ_θθ⟩/S, ``min`` = most compressive bin, with S = ``scene.stress_scale`` (T* for a
    drop, the outer tension for an annulus). The 1D axisymmetric state of the same scene
    (``axisym``, when known) gives the unwrinkled value.
    """
    lo, hi = zone
    if lo is None or hi is None or not scene.stress_scale:
        return None
    S = scene.stress_scale / scene.Y            # stress scale in the problem's units (Y)
    r, s, a = [], [], []
    for p in profiles:
        r.append(p.r), s.append(p.sigma_tt), a.append(p.weight)
    r, s, a = np.concatenate(r), np.concatenate(s), np.concatenate(a)
    sel = (r > lo) & (r < hi)
    if exclude is not None:
        sel &= ~((r > exclude[0]) & (r < exclude[1]))
    if sel.sum() < 3:
        return None
    res = {"zone": [lo * scene.length_scale, hi * scene.length_scale],
           "mean_over_S": float(np.sum(s[sel] * a[sel]) / np.sum(a[sel]) / S),
           "min_over_S": float(np.min(s[sel]) / S), "S": scene.stress_scale,
           "definition": "angle-averaged sigma_tt over the TFT wrinkled zone L_I<r<L_O "
                         "(contact-line bending layer R +- 6 l* excluded) / S"}
    if axisym is not None and getattr(axisym, "r", None) is not None:
        rr = np.asarray(axisym.r) / scene.length_scale
        sel1 = (rr > lo) & (rr < hi)
        if exclude is not None:
            sel1 &= ~((rr > exclude[0]) & (rr < exclude[1]))
        if sel1.any():
            ntt = np.asarray(axisym.N_tt)[sel1] / scene.stress_scale
            res["axisymmetric_min_over_S"] = float(np.min(ntt))
            res["axisymmetric_mean_over_S"] = float(np.trapezoid(ntt * rr[sel1], rr[sel1]) /
                                                    np.trapezoid(rr[sel1], rr[sel1]))
    return res


def _si_extent(ext, L: float) -> dict:
    d = ext.to_dict()
    for k in ("lame_fit", "crossing"):
        d[k] = None if d[k] is None else d[k] * L
    d["fit_range"] = None if d["fit_range"] is None else [v * L for v in d["fit_range"]]
    return d


def _rel(a, b):
    if a is None or b is None or b == 0:
        return None
    return float((a - b) / abs(b))


def _errors(out: dict, leading_order: dict | None, axisym_fvk: dict | None,
            tension_field: dict | None) -> dict[str, Any]:
    """Relative differences to the references (1D full FvK; leading-order TFT; the Lamé
    tension field)."""
    e: dict[str, Any] = {}
    ext = out.get("stress_extent") or {}
    if axisym_fvk:
        e["vs_axisym_fvk"] = {"T_I": _rel(out.get("T_I"), axisym_fvk.get("T_I")),
                              "T_O": _rel(out.get("T_O"), axisym_fvk.get("T_O")),
                              "center_deflection": _rel(out.get("center_deflection"),
                                                        axisym_fvk.get("center_deflection")),
                              "note": "exact reference for the axisymmetric branch; a "
                                      "wrinkled state differs from it by physics"}
    if leading_order:
        wr = out.get("wrinkles") or {}
        e["vs_leading_order"] = {"T_I": _rel(out.get("T_I"), leading_order.get("T_I")),
                                 "phi": _rel(out.get("phi"), leading_order.get("phi")),
                                 "L_I": _rel(wr.get("L_I"), leading_order.get("L_I")),
                                 "L_O": _rel(wr.get("L_O"), leading_order.get("L_O")),
                                 "L_O_stress": _rel(ext.get("lame_fit"),
                                                    leading_order.get("L_O")),
                                 "L_O_crossing": _rel(ext.get("crossing"),
                                                      leading_order.get("L_O")),
                                 "note": "TFT/leading order: differs by O((gamma/Y)^(1/3)) "
                                         "and finite-bendability corrections"}
    if tension_field and out.get("wrinkles"):
        e["vs_tension_field"] = {"L_O": _rel(out["wrinkles"]["L_O"], tension_field.get("L")),
                                 "L_O_stress": _rel(ext.get("lame_fit"), tension_field.get("L")),
                                 "L_O_crossing": _rel(ext.get("crossing"),
                                                      tension_field.get("L"))}
    return e
