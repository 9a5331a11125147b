"""The stiff and extreme matrix machinery (fvkfem.validation.extreme), without the runs.

* the generated case files load and carry the intended governing numbers (gamma/Y,
  eps^-1, tau_bar, R_out/R) as computed by the package's Scene;
* the 1-norm condition estimate equals numpy's exact kappa_1 on small matrices (Higham-
  Tisseur estimation is exact or a slight underestimate: within 10 % here);
* the outcome classification turns NaN, untyped exceptions and unverified numbers into
  BUG, typed errors into a diagnostic naming the cause, and agreement into verified.
"""

import math

import numpy as np
import pytest
import scipy.sparse as sp

from fvkfem.validation import extreme

PHYS = ("gamma/Y=1e-06", "tau_bar=0.001", "theta_Y=175", "R_out/R=100", "eps^-1=1e+06",
        "thick sheet (l_bc = R)", "drop near edge")


@pytest.mark.parametrize("name", PHYS)
def test_case_yaml_governing_numbers(name):
    from fvkfem.case.loader import load_case_text
    from fvkfem.case.scene import Scene

    e = {x.name: x for x in extreme.matrix_entries()}[name]
    for axi in ((False, True) if e.offset == 0 else (False,)):
        sc = Scene.from_case(load_case_text(extreme.case_yaml(e, axisymmetric=axi)))
        assert sc.use_axisymmetric_1d is axi
        assert sc.gamma_tilde == pytest.approx(e.gamma_tilde, rel=1e-12)
        assert sc.bendability == pytest.approx(e.bendability, rel=1e-12)
        assert sc.tau_bar_inf == pytest.approx(e.tau_bar, rel=1e-12)
        assert sc.outer_radius_nd == pytest.approx(e.rho, rel=1e-12)
        assert sc.drops_nd[0].center[0] == pytest.approx(e.offset, rel=1e-12)
        assert sc.needs_stability


def test_matrix_covers_the_issue():
    full = extreme.matrix_entries()
    vals = lambda attr: {getattr(e, attr) for e in full}  # noqa: E731
    assert {1e-6, 1e-4, 1e-2, 1e-1} <= vals("gamma_tilde")
    assert {1e-3, 1e-1, 1.0, 1e2, 1e3} <= vals("tau_bar")
    assert {5.0, 90.0, 175.0} <= vals("theta_deg")
    assert {5.0, 100.0} <= vals("rho")
    assert max(vals("bendability")) == 1e6 and min(vals("bendability")) == 1.0
    assert any(e.offset > 0 for e in full)
    quick = extreme.matrix_entries(quick=True)
    assert 0 < len(quick) < len(full) and all(q in full for q in quick)


@pytest.mark.parametrize("seed", [0, 1])
def test_condition_estimate_matches_exact(seed):
    rng = np.random.default_rng(seed)
    n = 60
    A = sp.random(n, n, density=0.1, random_state=seed)
    A = A + A.T + sp.diags(np.geomspace(1e-6, 1.0, n))     # symmetric, kappa ~ 1e6+
    A = A.tocsr()
    exact = np.linalg.cond(A.toarray(), 1)
    est = extreme.condition_1norm(A)
    assert 0.9 * exact <= est <= exact * (1 + 1e-9)
    d = np.abs(A.diagonal())
    S = np.diag(1 / np.sqrt(d))
    exact_j = np.linalg.cond(S @ A.toarray() @ S, 1)
    assert extreme.condition_1norm(A, scaled=True) == pytest.approx(exact_j, rel=0.1)
    assert rng is not None


def test_condition_estimate_singular_is_inf():
    A = sp.csr_matrix(np.array([[1.0, 1.0], [1.0, 1.0]]))
    assert math.isinf(extreme.condition_1norm(A))


def _row(one=None, two=None, **kw):
    e = extreme.replace(extreme.BASE, **kw)
    return {"entry": e.name, "factor": e.factor, "params": extreme.asdict(e),
            "1d": one or {"run": False}, "2d": two or {"run": False}}


def _summary(T_I=0.6, T_O=0.6, w0=-4e-5, **kw):
    s = {"converged": True, "T_I": T_I, "T_O": T_O, "center_deflection": w0,
         "newton_iterations": 3, "diagnostics": [], "events": [], "dofs": 1000,
         "theory": {"leading_order": {"T_I": T_I, "wrinkled": False}}}
    s.update(kw)
    return s


def test_classify_verified_and_bugs():
    ok = _row({"run": True, "error": None, "summary": _summary()},
              {"run": True, "error": None, "summary": _summary(T_I=0.6 * (1 + 1e-4))})
    res = extreme.classify(ok)
    assert res["outcome"] == "verified (2D + 1D)" and not res["bugs"]
    # a 1 % difference between the 2D and the 1D taut states is a silent wrong number
    off = _row({"run": True, "error": None, "summary": _summary()},
               {"run": True, "error": None, "summary": _summary(w0=-4e-5 * 1.01)})
    assert extreme.classify(off)["outcome"] == "BUG"
    # NaN
    nan = _row({"run": True, "error": None, "summary": _summary(T_I=float("nan"))})
    assert extreme.classify(nan)["outcome"] == "BUG"
    # untyped exception
    bug = _row({"run": True, "summary": None,
                "error": {"class": "ValueError", "message": "x", "bug": True}})
    assert extreme.classify(bug)["outcome"] == "BUG"
    # jump T_O - T_I != gamma cos theta in 1D
    jump = _row({"run": True, "error": None, "summary": _summary(T_O=0.61)})
    assert extreme.classify(jump)["outcome"] == "BUG"


@pytest.mark.parametrize("cls,msg,expected", [
    ("ResolutionError", "mesh too coarse for the predicted wrinkles: 3.5 elements",
     "mesh too coarse for the predicted wrinkles"),
    ("ConvergenceError", "Newton did not converge in 30 iterations", "non-convergence"),
    ("ModelValidityError", "no axisymmetric solution", "model validity"),
    ("NumericalError", "tangent singular at iteration 3", "ill-conditioning"),
])
def test_classify_diagnostics(cls, msg, expected):
    row = _row(two={"run": True, "summary": None,
                    "error": {"class": cls, "message": msg, "input": False}},
               offset=1.0)
    res = extreme.classify(row)
    assert res["outcome"] == f"diagnosed: {expected}" and not res["bugs"]


def test_classify_input_rejected():
    err = {"class": "CaseError", "input": True,
           "message": "boundary.outer.pretension: got 1551; allowed: < E t (strain < 100 %)"}
    row = _row({"run": True, "summary": None, "error": err},
               {"run": True, "summary": None, "error": err})
    assert extreme.classify(row)["outcome"] == "diagnosed: input rejected (model validity)"
