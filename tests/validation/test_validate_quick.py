"""``fvkfem validate --quick`` passes: every quick requirement, run as CI runs it.

The quick validation runs in a subprocess (the CLI, single-threaded BLAS) into a
temporary report (``--report``: the report, its JSON twin and the figures go there; the
committed validation/REPORT.md is left alone). Every registered quick case must appear
with passed = true. Measured: ~2-3 min on the 2-core machine under load (see the helper
report of issue 6); the quick sets are sized for that.
"""

import json
import os
import subprocess
import sys

from fvkfem.validation.registry import REGISTERED, load_case


def test_validate_quick_passes(tmp_path):
    report = tmp_path / "REPORT.md"
    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1",
               OPENBLAS_NUM_THREADS="1", MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-m", "fvkfem", "validate", "--quick",
                           "--report", str(report)], capture_output=True, text=True,
                          env=env, timeout=900)
    out = report.with_suffix(".json")
    assert out.is_file(), f"no report written (exit {proc.returncode}):\n{proc.stderr[-4000:]}"
    data = json.loads(out.read_text())
    expected = [n for n in REGISTERED if load_case(n).quick]
    failed = {n: data[n]["summary"] for n in data if not data[n]["passed"]}
    assert not failed, f"failed: {failed}\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
    assert sorted(data) == sorted(expected), "quick cases missing from the report"
    assert proc.returncode == 0, proc.stderr[-4000:]
    text = report.read_text()
    assert "Mode: quick" in text and "FAIL" not in text
    assert f"{len(expected)}/{len(expected)} requirements pass" in text
    assert (tmp_path / "figures").is_dir()
