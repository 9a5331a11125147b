"""Runs that cannot fit or cannot work stop early, with a diagnostic (issue 13, items 5-6).

* the memory guard: the mesh's predicted DOFs and peak memory (bytes per DOF of
  fvkfem.geometry.budget) are compared with ``--max-memory`` and the machine's free memory
  before meshing, for every run (a taut scene too): the refusal exits 3, names the
  estimate and the refinement that would fit, and that refinement does fit;
* loads outside the FvK model altogether (a plate slope ≫ 1) are refused before any
  computation, exit 3, naming the key — a pressure of 1e12 Pa, a pressure path to 1e30 Pa
  (then ``continuation.stop``);
* a continuation that cannot make progress stops after a bounded number of failed steps
  (``StepControl.max_cuts``), naming the parameter value it reached.
"""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
import yaml

from fvkfem.cli import main
from fvkfem.errors import ConvergenceError
from fvkfem.numerics.arclength import pseudo_arclength

ROOT = Path(__file__).resolve().parents[2]


def _case(tmp_path: Path, name: str, edit) -> Path:
    d = yaml.safe_load((ROOT / "cases" / "clamped_plate.yaml").read_text())
    d["name"] = name
    d["output"] = {"fields": False, "pictures": False}
    edit(d)
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return p


def test_memory_guard_refuses_with_the_estimate_and_a_refinement_that_fits(tmp_path,
                                                                           capsys):
    case = _case(tmp_path, "guarded", lambda d: None)      # a taut plate: no wrinkles
    t0 = time.perf_counter()
    rc = main(["run", str(case), "--out", str(tmp_path / "o"), "--quiet",
               "--refinement", "8", "--max-memory", "0.6"])
    err = capsys.readouterr().err
    assert rc == 3 and time.perf_counter() - t0 < 60         # before meshing
    assert "too large for the memory" in err and "--max-memory 0.6 GB" in err
    m = re.search(r"--refinement ([0-9.e+-]+)\) would fit", err)
    assert m, err
    fit = float(m.group(1))
    assert 0 < fit < 8
    assert not (tmp_path / "o" / "fields.vtu").exists()
    # the refinement it names fits under the same limit: the run goes ahead
    rc = main(["run", str(case), "--out", str(tmp_path / "o2"), "--quiet",
               "--refinement", f"{min(fit, 1.0):.3g}", "--max-memory", "0.6"])
    assert rc == 0


def test_a_limit_below_the_process_itself_says_that_no_mesh_fits(tmp_path, capsys):
    """--max-memory below the process's own base (fvkfem.geometry.budget.MEMORY_BASE):
    no refinement can fit, and the refusal says so instead of "refinement <= 0"."""
    case = _case(tmp_path, "tiny", lambda d: None)
    rc = main(["run", str(case), "--out", str(tmp_path / "o"), "--quiet",
               "--max-memory", "0.001"])
    err = capsys.readouterr().err
    assert rc == 3 and "too large for the memory" in err
    assert "no mesh fits" in err and "refinement <= 0" not in err


@pytest.mark.parametrize("edit, key", [
    (lambda d: d["loads"].update(pressure=1e12), "loads.pressure"),
    (lambda d: (d["loads"].update(pressure=0.0),
                d.update(continuation={"parameter": "pressure", "start": 0.0,
                                       "stop": 1e30})), "continuation.stop"),
])
def test_loads_outside_the_model_are_refused_at_once(tmp_path, capsys, edit, key):
    case = _case(tmp_path, "hopeless", edit)
    t0 = time.perf_counter()
    rc = main(["run", str(case), "--out", str(tmp_path / "o"), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 3 and time.perf_counter() - t0 < 20
    assert "outside the model" in err and key in err and "refused before any" in err
    assert "Traceback" not in err


class _Hopeless:
    """A problem whose equilibria do not exist beyond λ = 0: R = x + λ e^{x²}... its
    Newton corrector diverges for every step away from λ = 0."""

    inertia_offset = 0

    def __init__(self):
        self.lam, self.calls = 0.0, 0

    def get_param(self, name):
        return self.lam

    def set_param(self, name, value):
        self.lam = float(value)

    def residual(self, x):
        self.calls += 1
        return x - self.lam * np.exp(x ** 2 * 50.0)

    def tangent(self, x):
        return sp.csr_matrix(np.diag(1.0 - self.lam * 100.0 * x * np.exp(x ** 2 * 50.0)))

    def energy(self, x):
        return float(0.5 * x @ x)

    def d_residual_d_param(self, x, name):
        return -np.exp(x ** 2 * 50.0)

    def split(self, x):
        return x[:0], x

    def force_scale(self):
        return 1.0


def test_a_path_that_cannot_progress_stops_after_a_bounded_number_of_failures():
    P = _Hopeless()
    with pytest.raises(ConvergenceError) as exc:
        pseudo_arclength(P, np.zeros(1), "lam", 0.0, 10.0, monitor_stability=False)
    msg = str(exc.value)
    assert "stalled at lam = " in msg and "consecutive failed steps" in msg
    assert exc.value.details.get("reached") is not None
    # at most max_cuts + 1 corrector attempts of at most max_iter iterations each
    assert P.calls < 11 * 12 + 20
