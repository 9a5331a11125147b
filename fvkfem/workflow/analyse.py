"""Measure a converged 2D state: the summary quantities of the contract, in SI units.

T_I, T_O, φ and the radial profiles come from :mod:`fvkfem.analysis.profiles` (angle
averages over the quadrature points, wet and dry sides kept apart); the wrinkle number,
amplitude and extent from :mod:`fvkfem.analysis.wrinkles` (azimuthal Fourier modes of w on
circles about the first drop's centre). On a cyclic sector, points are rotated into the
sector before sampling (w is invariant under the sector rotation), so the full sheet is
reported.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fvkfem.analysis.profiles import binned_profile, one_sided_value, outer_slope, polar_fields
from fvkfem.analysis.tension_field import stress_extent
from fvkfem.analysis.wrinkles import analyse_wrinkles, azimuthal_spectrum
from fvkfem.io.results import save_npz


def sampler(problem, x: np.ndarray):
    """w(points) on the full sheet (rotating points into a cyclic sector if needed)."""
    from fvkfem.analysis.sampling import deflection_sampler

    wat = deflection_sampler(problem)
    per = getattr(problem, "periodic", None)
    if per is None:
        return lambda p: wat(x, p)
    alpha = float(per.angle)

    def f(p):
        th = np.mod(np.arctan2(p[1], p[0]), alpha)
        r = np.hypot(p[0], p[1])
        q = np.vstack([r * np.cos(th), r * np.sin(th)])
        return wat(x, q)
    return f


def analyse_state(problem, x: np.ndarray, case, scene, ref, rec) -> dict[str, Any]:
    L, Y = scene.length_scale, scene.Y
    out: dict[str, Any] = {}
    diags: list[str] = []
    center = tuple(scene.drops_nd[0].center) if scene.drops_nd else (0.0, 0.0)
    wfun = sampler(problem, x)
    if scene.is_annulus:  # no material at the centre
        w0 = 0.0
        out["center_deflection"] = None
        diags.append("center_deflection: null for an annulus (the centre is in the hole)")
    else:
        w0 = float(wfun(np.array([[center[0]], [center[1]]]))[0])
        out["center_deflection"] = w0 * L
    q = problem.quadrature_fields(x)
    pf = polar_fields(q, center)
    R_out = scene.outer_radius_nd
    r_in = scene.inner_radius_nd or 0.0
    profiles: dict[str, np.ndarray] = {}
    if scene.has_drops:
        from fvkfem.fem.boundary import disc_elements

        R = scene.drops_nd[0].radius
        wet = disc_elements(problem.mesh, np.asarray(center), R)
        dry = np.setdiff1d(np.arange(problem.mesh.t.shape[1]), wet)
        T_guess = (ref.theory.get("leading_order") or {}).get("T_I") or scene.outer_tension
        ell = math.sqrt(scene.B / max(T_guess, 1e-300)) / L
        h_c = max(ell / 2, 2e-3)
        e_wet = np.r_[np.linspace(0.02, R - 0.25 * R, 30)[:-1], np.linspace(R - 0.25 * R, R, 60)]
        e_dry = np.r_[np.linspace(R, R + 0.25 * R, 60), np.linspace(R + 0.25 * R, R_out, 80)[1:]]
        p_wet, p_dry = binned_profile(pf, wet, e_wet), binned_profile(pf, dry, e_dry)
        win = max(4 * h_c, 0.02)
        T_I = one_sided_value(p_wet, "sigma_rr", R, win) * Y
        T_O = one_sided_value(p_dry, "sigma_rr", R, win) * Y
        out["T_I"], out["T_O"] = T_I, T_O
        ell_I = math.sqrt(scene.B / max(T_I, 1e-300)) / L
        ell_O = math.sqrt(scene.B / max(T_O, 1e-300)) / L
        sw, nw = outer_slope(p_wet, R, ell_I, -1, R)
        sd, nd = outer_slope(p_dry, R, ell_O, +1, R_out - R)
        for n in (nw, nd):
            if n:
                diags.append(n)
        out["phi"] = (math.atan(sw) - math.atan(sd)) if np.isfinite(sw) and np.isfinite(sd) else None
        out["phi_method"] = ("angle-averaged slope on each side sampled at 8..24 l* from the "
                             "contact line (outside the bending layer), quadratic fit "
                             "extrapolated to r = R; phi = atan(wet) - atan(dry)")
        g = scene.gamma
        out["phi_force_balance"] = math.atan(g * math.sin(math.radians(scene.contact_angle)) / T_I)
        profiles.update(r_wet=p_wet.r * L, srr_wet=p_wet.sigma_rr * Y, stt_wet=p_wet.sigma_tt * Y,
                        w_wet=p_wet.w * L, r_dry=p_dry.r * L, srr_dry=p_dry.sigma_rr * Y,
                        stt_dry=p_dry.sigma_tt * Y, w_dry=p_dry.w * L)
        exclude = [(R - 6 * ell, R + 6 * ell)]
        out["hoop_stress"] = hoop_residual([p_wet, p_dry], ref, scene, (R - 6 * ell, R + 6 * ell))
        taut = p_dry
    else:
        edges = np.linspace(max(r_in, 1e-3), R_out, 120)
        p_all = binned_profile(pf, None, edges)
        profiles.update(r=p_all.r * L, srr=p_all.sigma_rr * Y, stt=p_all.sigma_tt * Y,
                        w=p_all.w * L)
        out["T_I"] = out["T_O"] = None
        out["phi"] = None
        exclude = []
        out["hoop_stress"] = hoop_residual([p_all], ref, scene, None)
        taut = p_all
    out["stress_extent"] = _si_extent(stress_extent(taut.r, taut.sigma_rr, taut.sigma_tt, R_out), L)
    # wrinkles
    r_lo = max(r_in + 0.02, 0.5 * (ref.L_I or 0.5))
    room = R_out - math.hypot(*center)  # circles about an off-centre drop stay on the sheet
    r_hi = min(1.25 * (ref.L_O or 0.8 * room), 0.97 * room)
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
    wr = analyse_wrinkles(spec, exclude=exclude, min_amplitude=1e-4 * scale)
    if wr is not None:
        out["wrinkles"] = {"number": wr.number, "amplitude": wr.amplitude * L,
                           "L_I": wr.L_I * L, "L_O": wr.L_O * L,
                           "second_number": wr.second_number, "dominance": wr.dominance,
                           "criterion": wr.criterion,
                           "relative_amplitude": wr.amplitude / scale}
        profiles.update(r_wrinkle=wr.r * L, amplitude=wr.amplitude_profile * L,
                        rms=wr.rms_profile * L)
    else:
        out["wrinkles"] = None
    out["errors"] = _errors(out, ref, scene)
    save_npz(rec.out_dir / "profiles.npz", **profiles)
    rec._profiles = profiles
    rec._spectrum = spec
    for d in diags:
        rec.diagnose(d)
    return out


def hoop_residual(profiles, ref, scene, exclude: tuple[float, float] | None) -> dict | None:
    """Angle-averaged hoop stress in the tension-field wrinkled zone, relative to T*.

    Tension-field theory has ⟨σ_θθ⟩ = 0 for L_I < r < L_O (the reference zone of the
    theory, ``ref.L_I``..``ref.L_O``); a finite-bendability state keeps a residual
    compression of order B k² (k = m/r the wrinkle wavenumber). Reported over the bins
    inside the zone, the bending layer ``exclude`` around the contact line left out:
    ``mean`` = area-weighted mean of ⟨σ_θθ⟩/S, ``min`` = most compressive bin, with
    S = ``scene.stress_scale`` (T* for a drop, the outer tension for an annulus). The 1D
    axisymmetric state of the same scene (when known) gives the unwrinkled value.
    """
    if ref.L_I is None or ref.L_O is None or not scene.stress_scale:
        return None
    S = scene.stress_scale / scene.Y            # stress scale in the problem's units (Y)
    lo, hi = ref.L_I, ref.L_O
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
    ax = getattr(ref, "axisym", None)
    if ax is not None and getattr(ax, "r", None) is not None:
        rr = np.asarray(ax.r) / scene.length_scale
        sel1 = (rr > lo) & (rr < hi)
        if exclude is not None:
            sel1 &= ~((rr > exclude[0]) & (rr < exclude[1]))
        if sel1.any():
            ntt = np.asarray(ax.N_tt)[sel1] / scene.stress_scale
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


def _errors(out: dict, ref, scene) -> dict[str, Any]:
    """Relative differences to the references (1D full FvK; leading-order TFT)."""
    e: dict[str, Any] = {}
    ext = out.get("stress_extent") or {}
    ax = ref.theory.get("axisym_fvk")
    if ax:
        e["vs_axisym_fvk"] = {"T_I": _rel(out.get("T_I"), ax.get("T_I")),
                              "T_O": _rel(out.get("T_O"), ax.get("T_O")),
                              "center_deflection": _rel(out.get("center_deflection"),
                                                        ax.get("center_deflection")),
                              "note": "exact reference for the axisymmetric branch; a "
                                      "wrinkled state differs from it by physics"}
    lo = ref.theory.get("leading_order")
    if lo:
        wr = out.get("wrinkles") or {}
        e["vs_leading_order"] = {"T_I": _rel(out.get("T_I"), lo.get("T_I")),
                                 "phi": _rel(out.get("phi"), lo.get("phi")),
                                 "L_I": _rel(wr.get("L_I"), lo.get("L_I")),
                                 "L_O": _rel(wr.get("L_O"), lo.get("L_O")),
                                 "L_O_stress": _rel(ext.get("lame_fit"), lo.get("L_O")),
                                 "L_O_crossing": _rel(ext.get("crossing"), lo.get("L_O")),
                                 "note": "TFT/leading order: differs by O((gamma/Y)^(1/3)) "
                                         "and finite-bendability corrections"}
    tf = ref.theory.get("tension_field")
    if tf and out.get("wrinkles"):
        e["vs_tension_field"] = {"L_O": _rel(out["wrinkles"]["L_O"], tf.get("L")),
                                 "L_O_stress": _rel(ext.get("lame_fit"), tf.get("L")),
                                 "L_O_crossing": _rel(ext.get("crossing"), tf.get("L"))}
    return e
