"""`fvkfem run` on every case in cases/ (reduced resolution): it succeeds and its summary
carries every contract key (design.md, "Interfaces")."""

import json
import re
from pathlib import Path

import pytest

from fvkfem.case.loader import load_case
from fvkfem.cli import main
from fvkfem.io.results import SUMMARY_KEYS

CASES = sorted((Path(__file__).resolve().parents[1] / "cases").glob("*.yaml"))
# reduced resolution per case (the default meshes are for production runs); the quickstart
# runs at 0.6 (--allow-coarse: ~1 CPU-min on its auto sector, m fixed by the sector) and,
# with -m slow, as a user runs it (refinement 1, ~2.3 CPU-min)
REFINEMENT = {"quickstart": 0.6, "several_drops": 0.25, "taut_drop": 0.25,
              "lame_annulus": 0.3, "two_drops": 0.3, "off_centre_drop": 0.3,
              "two_drops_seeded": 0.3}
# slow (~3 min: a flat wrinkled branch, energy descent); the annulus' wrinkling stays in the
# default suite through tests/workflow/test_eigen_1d_vs_2d.py (its per-m spectrum),
# tests/numerics/test_minimize.py (a flat unstable annulus wrinkles) and
# tests/workflow/test_sector_equivalence.py (sector = full annulus)
# two_drops and off_centre_drop: wrinkled full sheets, a continuation to eps^-1 = 1e3 (~15
# min at refinement 0.3); their summaries, references and pictures stay in the default
# suite through tests/workflow/test_drops_summary.py (the same scene on a short path)
# two_drops_seeded (~50 s with its pictures): the same run without fields and pictures is
# in the default suite (tests/workflow/test_seed.py)
SLOW_CASES = {"lame_annulus", "two_drops", "off_centre_drop", "two_drops_seeded"}
PARAMS = [pytest.param(p, REFINEMENT.get(p.stem, 0.5), id=p.stem,
                       marks=[pytest.mark.slow] if p.stem in SLOW_CASES else [])
          for p in CASES] + \
    [pytest.param(p, 1.0, id=f"{p.stem}-as-written", marks=[pytest.mark.slow])
     for p in CASES if p.stem == "quickstart"]


def test_cases_exist():
    names = {p.stem for p in CASES}
    assert {"quickstart", "taut_drop", "several_drops", "lame_annulus", "clamped_plate",
            "large_deflection_plate"} <= names


@pytest.mark.parametrize("case, refinement", PARAMS)
def test_run_case(case, refinement, tmp_path, capsys):
    out = tmp_path / case.stem
    coarse = ["--allow-coarse"] if refinement < 1 else []
    rc = main(["run", str(case), "--out", str(out), "--quiet",
               "--refinement", str(refinement)] + coarse)
    summary = json.loads((out / "summary.json").read_text())
    assert rc == 0, summary.get("reason")
    missing = [k for k in SUMMARY_KEYS if k not in summary]
    assert not missing
    assert summary["converged"] is True
    assert summary["dofs"] > 0 and summary["wall_time_s"] > 0
    if case.stem == "lame_annulus":  # no material at the centre
        assert summary["center_deflection"] is None
    else:
        assert summary["center_deflection"] is not None and summary["center_deflection"] < 0
    if "drop" in case.stem or case.stem == "quickstart":
        assert summary["T_I"] > 0 and summary["T_O"] > 0 and summary["phi"] > 0
    assert (out / "run.log").stat().st_size > 0
    if case.stem == "quickstart":  # the main job wrinkles, and says how
        assert summary["wrinkles"] is not None and summary["wrinkles"]["number"] >= 10
        assert any(e["event"] == "onset" for e in summary["events"])
        _assert_sector_wrinkling(summary)
        _assert_summary_reads_right(summary)
        _assert_header_quotes_this_run(case.read_text(), summary)
        # its pictures: the 3D view framed on the wrinkled zone and the whole sheet, the
        # profiles, the spectrum and the continuation path
        for name in ("sheet_3d.png", "sheet_3d_full.png", "w_nonaxisymmetric.png",
                     "hoop_stress.png", "stress_profiles.png", "wrinkle_amplitude.png",
                     "spectrum.png", "continuation.png"):
            assert (out / name).stat().st_size > 0, name
    elif refinement < 1 and summary["theory"].get("fourier_stability", {}).get("stable") is False:
        assert any("resolution" in d for d in summary["diagnostics"])
    if "drop" in case.stem and case.stem not in ("quickstart", "taut_drop"):
        _assert_every_drop(case, summary, out)


def _assert_every_drop(case: Path, s: dict, out: Path) -> None:
    """Issue 17 item 3: one ``drops`` entry per drop of the case (its centre and radius,
    contact-line tensions, phi, its references and where they come from), the top-level
    keys the first drop's; a scene below the membrane onset without axial symmetry is
    measured against its 2D tension field (per drop, with the source named) and its
    pictures show every drop and that reference."""
    drops = load_case(case).drops
    assert len(s["drops"]) == len(drops)
    for k, (d, c) in enumerate(zip(s["drops"], drops)):
        assert d["index"] == k and d["center"] == pytest.approx(list(c.center))
        assert d["radius"] == pytest.approx(c.radius)
        assert d["T_I"] > 0 and d["T_O"] > 0 and d["phi"] > 0
        assert d["reference"]["zone_source"]
    assert s["T_I"] == s["drops"][0]["T_I"] and s["phi"] == s["drops"][0]["phi"]
    if s["theory"].get("tension_field_2d") is None:
        return
    for k, d in enumerate(s["drops"]):
        tf = d["reference"]["tension_field_2d"]
        assert "tension-field solution" in d["reference"]["zone_source"]
        e = d["errors"]["vs_tension_field_2d"]
        assert e["T_I"] == pytest.approx(d["T_I"] / tf["T_I"] - 1.0)
        assert "2D tension-field solution" in e["source"]
        assert len(d["tension_field_2d"]["windows"]["angle"]) == 18
        assert (out / f"drop_{k + 1}.png").stat().st_size > 0
    for name in ("drops.png", "tension_field_reference.png"):
        assert (out / name).stat().st_size > 0, name


def _assert_sector_wrinkling(s: dict) -> None:
    """The reduced default-suite version of tests/workflow/test_wrinkles_sectors.py (slow):
    the same drop (gamma/Y = 1e-3, tau_bar ~ 0.1, eps^-1 = 1e3) wrinkles on its sector of
    360/m_c degrees with the sector's wavenumber (m_c from the run's own 1D Fourier
    stability), below the axisymmetric energy of the same mesh (the run's 'energy gain'
    event), with the hoop compression of the TFT zone relaxed against the axisymmetric
    state, and a taut outer field that is Lame (tight fit; its zero beyond the local
    crossing where wrinkling has relaxed the zone)."""
    m_c = s["theory"]["fourier_stability"]["critical_m"]
    assert s["sector_deg"] == pytest.approx(360.0 / m_c)
    assert s["wrinkles"]["number"] == m_c
    gain = next(e for e in s["events"] if e["event"] == "energy gain")
    assert gain["energy_wrinkled"] < gain["energy_axisymmetric"]
    hoop = s["hoop_stress"]
    assert abs(hoop["mean_over_S"]) < abs(hoop["axisymmetric_mean_over_S"])
    ext = s["stress_extent"]
    assert ext["misfit"] < 1e-3
    if abs(hoop["mean_over_S"]) < 0.9 * abs(hoop["axisymmetric_mean_over_S"]):
        assert ext["lame_fit"] > ext["crossing"]


def _assert_summary_reads_right(s: dict) -> None:
    """Issue 14: the stability of the primary branch and of the final state are named as
    such (the axisymmetric branch lost stability at the onset; the wrinkled state analysed
    is a minimum), and the relative amplitude is the slope amplitude A N / r at the
    amplitude's peak, so it lies between A N / L_O and A N / L_I."""
    st = s["stability"]
    assert set(st) == {"primary_branch", "final_state"}
    assert st["primary_branch"]["stable"] is False
    assert st["primary_branch"]["eps_inv"] < s["scene"]["bendability"]
    assert st["final_state"]["stable"] is True
    wr = s["wrinkles"]
    slope = wr["amplitude"] * wr["number"]
    assert slope / wr["L_O"] <= wr["relative_amplitude"] <= slope / wr["L_I"]
    assert "A N / r" in wr["relative_amplitude_definition"]


def _assert_header_quotes_this_run(text: str, s: dict) -> None:
    """The numbers the quickstart's header comment quotes are the ones this run's theory
    computes (to the last printed digit): the comment cannot drift from the code."""
    header = " ".join(line.lstrip("# ") for line in text.splitlines() if line.startswith("#"))
    lo, fs = s["theory"]["leading_order"], s["theory"]["fourier_stability"]

    def quoted(pattern: str) -> str:
        m = re.search(pattern, header)
        assert m, f"header no longer quotes {pattern!r}"
        return m.group(1)

    for pattern, value in ((r"tau_bar_inf = ([0-9.]+)", lo["tau_bar_inf"]),
                           (r"relaxes to T_inf = ([0-9.]+) N/m", lo["T_inf"]),
                           (r"T_I = ([0-9.]+) N/m", lo["T_I"]),
                           (r"L_I = ([0-9.]+) mm \.\.", lo["L_I"] * 1e3),
                           (r"\.\. L_O = ([0-9.]+) mm, well", lo["L_O"] * 1e3),
                           (r"slope phi = ([0-9.]+) rad", lo["phi"])):
        q = quoted(pattern)
        digits = len(q.split(".")[1]) if "." in q else 0
        assert abs(float(q) - value) <= 0.5 * 10.0 ** -digits, (pattern, q, value)
    assert int(quoted(r"m_c = (\d+) at the onset")) == fs["critical_m"]
