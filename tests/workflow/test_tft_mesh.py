"""The full-sheet mesh designed from the tension field (fvkfem.workflow.tft_mesh) and its
star-shaped size zones (fvkfem.geometry.spec.Zone, sizing.ZoneTerm)."""

import math

import numpy as np
import pytest

from fvkfem.geometry.sizing import ZoneTerm
from fvkfem.geometry.spec import Zone
from fvkfem.theory.tension_field import solve_tension_field
from fvkfem.workflow.tft_mesh import cm_number, envelope_fit, wavelength


def test_cm_number_is_its_closed_form_and_scales_as_eps_to_the_minus_quarter():
    """N_CM = pi^(1/2) r_m^(3/4) (T_I R / (B l^2))^(1/4) (module docstring), so
    N_CM ~ B^(-1/4) exactly."""
    B, T, R, a, b = 1e-6, 3e-3, 1.0, 0.9, 1.9
    r_m, ell = 0.5 * (a + b), b - a
    assert cm_number(B, T, R, a, b) == pytest.approx(
        math.sqrt(math.pi) * r_m ** 0.75 * (T * R / (B * ell ** 2)) ** 0.25, rel=1e-12)
    assert wavelength(B, T * R / r_m, ell) == pytest.approx(2 * math.pi * r_m /
                                                          cm_number(B, T, R, a, b))
    assert cm_number(B / 16, T, R, a, b) / cm_number(B, T, R, a, b) == pytest.approx(2.0)


def test_cm_number_against_the_sector_scans_preferred_wrinkle_numbers():
    """Second method: the preferred N* of the sector energy scans (validation
    wrinkles_drop_sectors, validation/REPORT.md: gamma/Y = 1e-3, tau_bar = 0.1,
    N* = 19.4, 27.0, 38.6, 48.6, 67.3 at eps^-1 = 1e3 .. 1e5) against N_CM of the
    leading-order tension field of the same drop (fvkfem.theory.tension_field): the
    estimate is 9-22 % low, uniformly over two decades (the mesh designs for 1.1 N_CM and
    8 elements per design wavelength, >= 7 per measured one)."""
    tf, g = solve_tension_field(0.1), 1e-3
    T_I = tf.T_I_bar * g ** (2.0 / 3.0)           # T* = gamma^(2/3) Y^(1/3), units of Y
    ratios = [N / cm_number(g / e, T_I, 1.0, tf.L_I, tf.L_O)
              for e, N in zip((1e3, 3e3, 1e4, 3e4, 1e5), (19.4, 27.0, 38.6, 48.6, 67.3))]
    assert all(1.0 < q < 1.3 for q in ratios), ratios
    assert max(ratios) / min(ratios) < 1.15, ratios


def test_envelope_fit_encloses_a_spiky_zone():
    """The fitted upper (lower) curve lies above (below) the data in every direction and
    stays close to it on average (a neighbour's spike must not inflate the whole zone)."""
    th = 2 * np.pi * (np.arange(72) + 0.5) / 72
    data = 2.0 + 0.3 * np.cos(th) + 1.2 * np.exp(-((th - 1.0) / 0.15) ** 2)
    up = envelope_fit(th, data, upper=True)
    lo = envelope_fit(th, data, upper=False)
    assert np.all(Zone.series(tuple(up), th) >= data - 1e-12)
    assert np.all(Zone.series(tuple(lo), th) <= data + 1e-12)
    assert np.mean(Zone.series(tuple(up), th) - data) < 0.2


def _eval_gmsh(expr: str, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Evaluate a gmsh MathEval expression with numpy (its functions by name)."""
    ns = {"Sqrt": np.sqrt, "Cos": np.cos, "Sin": np.sin, "Acos": np.arccos,
          "Max": np.maximum, "Min": np.minimum, "x": x, "y": y}
    return eval(expr, {"__builtins__": {}}, ns)  # noqa: S307 (a test of our own string)


def test_zone_size_term_gmsh_expression_equals_its_numpy_form():
    """The gmsh string (Acos and the sign of y - c_y for the angle: MathEval has no
    Atan2) and the numpy form (arctan2) of one zone agree everywhere; inside the zone the
    size is h r / r_ref, outside it grows with the slope from the nearer boundary."""
    z = Zone(center=(0.4, -0.3), r_in=(0.9, 0.1, -0.05, 0.02, 0.0),
             r_out=(2.0, 0.3, 0.1, -0.1, 0.05), h=0.02, r_ref=1.0)
    t = ZoneTerm(z.center, z.r_in, z.r_out, z.h, z.r_ref, slope=0.3)
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-3, 3, 5000), rng.uniform(-3, 3, 5000)
    assert np.allclose(_eval_gmsh(t.gmsh(), x, y), t.numpy(x, y), rtol=1e-9, atol=1e-12)
    th = np.linspace(-np.pi, np.pi, 50)
    r = 0.5 * (Zone.series(z.r_in, th) + Zone.series(z.r_out, th))
    xs, ys = z.center[0] + r * np.cos(th), z.center[1] + r * np.sin(th)
    assert np.allclose(t.numpy(xs, ys), z.h * r / z.r_ref)
    out = Zone.series(z.r_out, th) + 0.5
    xo, yo = z.center[0] + out * np.cos(th), z.center[1] + out * np.sin(th)
    assert np.allclose(t.numpy(xo, yo), z.h * (out - 0.5) + 0.3 * 0.5)
    assert z.min_size() == pytest.approx(z.h * np.min(Zone.series(z.r_in, np.linspace(
        0, 2 * np.pi, 721))), rel=1e-12)


def test_zone_rejects_bad_coefficients():
    from fvkfem.errors import InputError
    for bad in (dict(r_in=(1.0, 0.1), r_out=(2.0,)), dict(r_in=(2.0,), r_out=(1.0,))):
        with pytest.raises(InputError, match="odd-length Fourier") as exc:
            Zone(center=(0, 0), h=0.1, r_ref=1.0, **bad)
        assert exc.value.path == "zones"


def _quickstart_scene(**edit):
    """cases/quickstart.yaml on the full disc (``sector: none``), edited."""
    from pathlib import Path

    from fvkfem.case.loader import parse_case, parse_yaml
    from fvkfem.case.scene import Scene
    data = parse_yaml((Path(__file__).resolve().parents[2] / "cases" /
                       "quickstart.yaml").read_text())
    data["discretization"]["sector"] = "none"
    for path, value in edit.items():
        node = data
        *head, last = path.split("__")
        for k in head:
            node = node[k]
        node[last] = value
    return Scene.from_case(parse_case(data))


def _reference(scene):
    from fvkfem.numerics.context import SolverContext
    from fvkfem.workflow.reference import reference_predictions
    return reference_predictions(scene, SolverContext())


@pytest.fixture(scope="module")
def quickstart_ref():
    """The reference phase of the quickstart scene (its 1D stability scan, the costly part);
    it does not depend on the sector, so the sector variant below shares it."""
    return _reference(_quickstart_scene())


def _plan(scene, ref=None):
    from fvkfem.workflow import mesh as wm
    ref = ref if ref is not None else _reference(scene)
    return ref, wm.plan(scene, ref), wm


def test_centred_wrinkled_full_disc_is_designed_from_the_axisymmetric_theory(quickstart_ref):
    """The quickstart drop on the full disc: its 1D state is unstable (m_c = 23), so the
    mesh is designed from the theory's zone (L_I, L_O of fvkfem.theory.finite_size), the
    design wrinkle number at least m_c, at a fraction of the DOFs of the sizes the
    sector runs use (measured: 1.29e5 against 5.7e5 Morley DOFs)."""
    from fvkfem.geometry import estimate
    scene = _quickstart_scene()
    ref, mp, wm = _plan(scene, quickstart_ref)
    assert ref.critical_m == 23 and mp.sector is None
    assert mp.design is not None and "isolated-drop tension-field theory" in mp.design["notes"][0]
    (d,) = mp.design["drops"]
    assert d["N_design"] == pytest.approx(max(1.1 * d["N_cm"], ref.critical_m))
    # the zone encloses the theory's L_I..L_O with the design margin, about the centre
    L = scene.length_scale
    lo, hi = d["zone_mean_radii"]
    d0 = ref.drops[0]
    assert lo == pytest.approx(0.85 * d0.L_I * L, rel=2e-3)
    assert hi == pytest.approx(1.15 * d0.L_O * L, rel=2e-3)
    # the resolution check sees the design: N and the zone's core circles
    (centre, N, r_lo, r_hi, n), = mp.checks
    assert N == d["N_design"] and (r_lo, r_hi) == pytest.approx((d0.L_I, d0.L_O))
    spec, _ = wm.mesh_spec(scene, ref)
    default = estimate(wm.geometry_from_scene(scene, sector_angle_deg=None), spec)
    designed = estimate(mp.geometry, mp.spec)
    assert designed.dofs(w="morley") < 0.35 * default.dofs(w="morley")


@pytest.mark.parametrize("edit, why", [
    ({"boundary__outer__pretension": 0.3}, "taut: tau_bar_inf above the onset"),
    ({"model__stability": False}, "no stability: no critical m"),
    ({"discretization__sector": "auto"}, "a sector"),
])
def test_full_disc_design_only_where_the_disc_will_wrinkle(edit, why, quickstart_ref):
    """Without a critical m of the 1D state (taut, or no stability analysis) or on a
    sector, the sizes stay those of mesh_spec (the calibrated taut-accuracy mesh)."""
    sector = "discretization__sector" in edit
    ref, mp, _ = _plan(_quickstart_scene(**edit), quickstart_ref if sector else None)
    assert mp.design is None, why
    if not any("sector" in k for k in edit):
        assert ref.critical_m is None, why      # the rule's reason: no critical m


def test_designed_full_disc_applies_h_wrinkle_and_says_the_tolerance_is_not_applied(
        quickstart_ref):
    """A designed mesh takes the case's h_wrinkle as the zone's size at its inner boundary
    (growing with r like the wavelength) and says that discretization.tolerance (a taut
    sizing) does not apply to it; without them the plan says nothing."""
    scene = _quickstart_scene()
    L = scene.length_scale
    _, plain, _ = _plan(scene, quickstart_ref)
    assert plain.diagnostics == ()
    (z0,) = plain.spec.zones
    h_w = 0.5 * z0.h * z0.r_in[0] / z0.r_ref * L        # half the designed size there [m]
    _, mp, _ = _plan(_quickstart_scene(discretization__h_wrinkle=h_w,
                                       discretization__tolerance=1e-3), quickstart_ref)
    (z,) = mp.spec.zones
    assert z.h * z.r_in[0] / z.r_ref * L == pytest.approx(h_w, rel=1e-12)
    assert z.r_in == z0.r_in and z.r_out == z0.r_out
    (msg,) = mp.diagnostics
    assert "discretization.tolerance = 0.001 is not applied" in msg
