"""The two constant sets of the approximant (eq. PhiAnalytical): the paper's typed A1..A3
and the computed ("fitted") ones: smooth join at tau_c + minimax error over [tau_c, 1e3].

Measured (see fvkfem/theory/approximant.py): paper 3.10 % at tau ~ 3.1; fitted 2.44 %
(equioscillating at tau ~ 0.56 and ~ 3.3); the wrinkled branch, common to both, 1.56 %.
"""

import numpy as np
import pytest

from fvkfem.errors import InputError
from fvkfem.theory.approximant import (A1, A2, A3, FITTED_CONSTANTS, PAPER_CONSTANTS,
                                       approximant_relative_error, fit_constants,
                                       get_constants, max_relative_error, phi_coeff_approx)
from fvkfem.theory.leading_order import universal_constants

TAU = np.logspace(-3, 3, 241)


@pytest.fixture(scope="module")
def errors():
    return {name: np.abs(approximant_relative_error(TAU, name)) for name in ("paper", "fitted")}


def test_paper_constants_kept_and_default():
    assert get_constants("paper").as_tuple() == (A1, A2, A3) == (0.839, 0.351, 1.069)
    assert phi_coeff_approx(3.0) == phi_coeff_approx(3.0, "paper")
    assert phi_coeff_approx(3.0, PAPER_CONSTANTS) == phi_coeff_approx(3.0, (A1, A2, A3))
    with pytest.raises(InputError):
        phi_coeff_approx(1.0, "best")


def test_paper_constants_error_is_3_10_percent(errors):
    e, tau = max_relative_error("paper")
    assert 0.0305 < e < 0.0310 and 2.5 < tau < 3.8
    assert errors["paper"].max() > 0.03  # the "within 3 %" fails by 0.1 %


def test_fitted_constants_within_3_percent(errors):
    e, tau = max_relative_error("fitted")
    assert e < 0.03
    assert e == pytest.approx(0.02443, abs=2e-4)  # measured best achievable
    assert errors["fitted"].max() < 0.0245
    # the wrinkled branch is shared: 1.56 % at tau ~ 0.034
    wr = TAU <= universal_constants().tau_c
    assert errors["fitted"][wr].max() == pytest.approx(errors["paper"][wr].max())
    assert errors["fitted"][wr].max() < 0.016


def test_fitted_join_is_smooth_paper_join_is_not():
    tc = universal_constants().tau_c
    h = 1e-6 * tc

    def jumps(cs):
        lo = np.array(phi_coeff_approx([tc - 2 * h, tc - h, tc], cs))
        hi = np.array(phi_coeff_approx([tc * (1 + 1e-15), tc + h, tc + 2 * h], cs))
        d_lo = (3 * lo[2] - 4 * lo[1] + lo[0]) / (2 * h)
        d_hi = (-3 * hi[0] + 4 * hi[1] - hi[2]) / (2 * h)
        return abs(hi[0] - lo[2]) / lo[2], abs(d_hi - d_lo) / abs(d_lo)

    v, d = jumps("fitted")
    assert v < 1e-8 and d < 1e-4
    v, d = jumps("paper")  # 3-digit constants: jumps 1.6e-4 (value), 2.4e-4 (slope)
    assert v > 1e-5 and d > 1e-4


def test_fitted_constants_are_reproduced_by_the_fit():
    cs, e = fit_constants()
    assert cs.as_tuple() == pytest.approx(FITTED_CONSTANTS.as_tuple(), rel=1e-8)
    assert e == pytest.approx(0.02443, abs=2e-4)
    tau = np.logspace(np.log10(universal_constants().tau_c), 3, 400)
    assert np.all(tau**2 + cs.A1 * tau + cs.A2 > 0)  # no pole on the taut branch
