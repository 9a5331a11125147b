"""Wrinkled drops on cyclic sectors, reduced sizes (the full studies are the validation
cases wrinkles_drop_sectors / wrinkles_annulus_tft / wrinkles_gamma_correction).

Scene: a centred drop, gamma/Y = 1e-3, tau_bar_inf = 0.1 < 0.2297 (wrinkled in TFT),
R_out = 8 R, theta = 90 deg, run through the pipeline on sectors of 360/m degrees.
References: the axisymmetric state of the same run (energy, hoop stress) and the package's
leading-order theory (T_I); the preferred wrinkle number is an interior minimum of the
wrinkling energy over m (issue 7 item 4).
"""

from pathlib import Path

import pytest

from fvkfem.workflow import sector_study as ss

GROUPS = ss.DropGroups(1e-3, 0.1, 1e3)
M_VALUES = (14, 20, 28)


@pytest.fixture(scope="module")
def scan(tmp_path_factory) -> dict[int, dict]:
    folder = tmp_path_factory.mktemp("scan")
    rows = ss.m_scan(GROUPS, M_VALUES, folder, log=lambda s: None)
    return {r["m"]: r for r in rows}


@pytest.mark.parametrize("m", M_VALUES)
def test_each_sector_wrinkles_with_its_wavenumber(scan, m):
    r = scan[m]
    assert r["status"] == "ok", r["reason"]
    assert r["switched"], "the axisymmetric state must be unstable on every sector here"
    assert r["dE_full"] < 0, "the wrinkled state must be lower in energy"
    assert r["N"] == m                       # the branch switch followed the sector's m
    # wrinkling relaxes the hoop compression in the TFT zone
    assert abs(r["hoop_mean"]) < abs(r["hoop_axisym_mean"])


def test_preferred_wrinkle_number_is_an_interior_minimum(scan):
    gains = {m: scan[m]["dE_full"] for m in M_VALUES}
    assert gains[20] < gains[14] and gains[20] < gains[28], gains
    assert ss.preferred_m(list(scan.values())) == 20


def test_hoop_stress_relaxes_further_at_higher_bendability(scan, tmp_path):
    """Same sector (m = 20), eps^-1 = 1e3 -> 3e3: the residual compression ~ B k^2 and the
    distance from onset both move toward the tension-field limit <sigma_tt> = 0."""
    g = ss.DropGroups(1e-3, 0.1, 3e3)
    r = ss.point_record(ss.run_case(g.case("e3e3_m20", sector=18.0), tmp_path))
    assert r["status"] == "ok" and r["switched"] and r["N"] == 20
    assert abs(r["hoop_mean"]) < abs(scan[20]["hoop_mean"])
    assert abs(r["hoop_mean"]) / abs(r["hoop_axisym_mean"]) < \
        abs(scan[20]["hoop_mean"]) / abs(scan[20]["hoop_axisym_mean"])
