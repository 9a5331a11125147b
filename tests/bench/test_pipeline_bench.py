"""Smoke run of the whole-job benchmark (``fvkfem bench --pipeline``) on a cheap case:
the row carries the phases, DOFs and memory of the run it made (not a timing test)."""

import json
import math
from pathlib import Path

from fvkfem.bench import pipeline_bench

CASES = Path(__file__).resolve().parents[2] / "cases"


def test_pipeline_bench_reports_its_run(tmp_path):
    data = pipeline_bench.study([(CASES / "clamped_plate.yaml", 0.5)], tmp_path / "w",
                                log=lambda s: None)
    (row,) = data["rows"]
    assert row["status"] == "ok", row.get("error")
    summary = json.loads((tmp_path / "w" / "clamped_plate" / "summary.json").read_text())
    assert row["dofs"] == summary["dofs"] > 0
    assert set(summary["timings_s"]) <= set(row["timings_s"]) and row["timings_s"]["solve"] > 0
    assert 0 < row["peak_rss_gb"] < 24 and math.isfinite(row["wall_s"])
    assert row["sector_deg"] is None and "full_sheet_dofs_estimate" not in row
    paths = pipeline_bench.write_report(data, tmp_path / "p.json", "smoke")
    assert "clamped_plate" in paths[1].read_text()


def test_sector_row_has_full_sheet_estimate():
    run = {"case": "x.yaml", "wall_s": 10.0, "peak_rss_gb": 1.0,
           "summary": {"status": "ok", "dofs": 1000, "sector_deg": 36.0,
                       "timings_s": {"solve": 2.0},
                       "path": [{"eps_inv": 10.0, "iterations": 0, "method": "newton"},
                                {"eps_inv": 20.0, "iterations": 4, "method": "newton"},
                                {"eps_inv": 30.0, "iterations": 9, "method": "branch-switch"},
                                {"eps_inv": 40.0, "iterations": 6, "method": "newton"}]}}
    row = pipeline_bench.describe(run)
    assert row["full_sheet_dofs_estimate"] == 10000
    assert math.isclose(row["full_sheet_solve_s_estimate"], 2.0 * 10 ** pipeline_bench.TIME_EXPONENT)
    assert row["newton_per_continuation_step"] == 5.0      # (4 + 6) / 2, switch excluded
    assert row["branch_switch_iterations"] == [9]
