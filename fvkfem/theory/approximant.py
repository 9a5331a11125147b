"""Closed-form approximant of the universal curve phi_coeff(tau_bar) (paper eq. PhiAnalytical).

phi / (gamma sin theta_Y / Y)^(1/3) ~ (C - 10 ln tau)^(1/3)                 tau <= tau_c
                                    ~ (tau + A3)/(tau^2 + A1 tau + A2)     tau >= tau_c

C = 1/(8k) + (10/3) ln k is computed from the universal solution (paper: C ~ -4.394);
A1, A2, A3 are the paper's fitted values, typed in (they are a fit, not derivable).
The wrinkled branch of the approximant drops the (20/3) ln L_I term of the exact identity
T_I^(-3) = C - 10 ln tau + (20/3) ln L_I (see :mod:`fvkfem.theory.tension_field`).
"""

from __future__ import annotations

import numpy as np

from fvkfem.theory.leading_order import check_tau_bar, solve_leading_order, universal_constants

__all__ = ["A1", "A2", "A3", "phi_coeff_approx", "T_I_bar_approx", "approximant_relative_error"]

#: paper's fitted constants of eq. (PhiAnalytical), typed in (not computed)
A1 = 0.839
A2 = 0.351
A3 = 1.069


def phi_coeff_approx(tau_bar):
    """Approximant (eq. PhiAnalytical) of phi_coeff = 1/T_I_bar; vectorised over tau_bar."""
    tau = np.asarray(tau_bar, dtype=float)
    bad = ~np.isfinite(tau) | (tau <= 0)
    if np.any(bad):
        check_tau_bar(float(tau[bad].ravel()[0]))  # raises InputError naming the value
    cst = universal_constants()
    with np.errstate(invalid="ignore", divide="ignore"):
        wrinkled = np.cbrt(cst.C - 10.0 * np.log(tau))
        taut = (tau + A3) / (tau**2 + A1 * tau + A2)
    out = np.where(tau <= cst.tau_c, wrinkled, taut)
    return float(out) if out.ndim == 0 else out


def T_I_bar_approx(tau_bar):
    """T_I_bar ~ 1/phi_coeff_approx (leading-order vertical balance)."""
    out = 1.0 / np.asarray(phi_coeff_approx(tau_bar))
    return float(out) if out.ndim == 0 else out


def approximant_relative_error(tau_bar):
    """phi_coeff_approx / phi_coeff_exact - 1 (vectorised)."""
    tau = np.atleast_1d(np.asarray(tau_bar, dtype=float))
    exact = np.array([solve_leading_order(float(t)).phi_coeff for t in tau.ravel()]).reshape(tau.shape)
    err = np.asarray(phi_coeff_approx(tau)) / exact - 1.0
    return float(err[0]) if np.ndim(tau_bar) == 0 else err
