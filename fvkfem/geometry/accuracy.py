"""The error model behind ``discretization.tolerance``: mesh sizes from an error target.

The reported quantities Q (T_I, T_O, w(0), phi) of a drop scene have a relative
discretisation error that is, to the accuracy the calibration needs, a sum over the
features of the mesh,

    e_Q = sum_f C_f (h_f / l_f)^p_f ,

each feature f resolving its own length l_f:

* ``tangential``: the element length along a contact line, h_t = 2 pi R / n_theta,
  against the radius R. The chord polygon's error (its area and perimeter, i.e. the
  load and the line force, and the curvature the straight edges miss) is O((h_t/R)^2)
  for every element; w(0) feels it most.
* ``radial``: the first layer across the contact line, h0, against the bending
  boundary-layer width l* = (B/T_I)^(1/2); the layers grow by ``growth`` away from it.
* ``isotropic``: elements without layers (Morley, see below): size h_c at the line
  against l*, held in a band of ``band`` l* and graded by ``grading``.
* ``window``: the size across the line (h0, or h_c) against the window over which the
  analysis fits T_I and T_O, w = max(2 l*, 0.02 R) (:mod:`fvkfem.workflow.analyse`):
  an element wider than the window leaves the one-sided fit one element's stress.

The constants C_f, p_f are per element (:data:`MODELS`), the largest over the quantities
and over the calibration scenes of ``validation/mesh_tolerance_calibration`` (the check
re-fits them and fails if a re-fitted constant exceeds the one stated here), and
:func:`contact_rule` splits the tolerance between the features (``SHARES``) and solves
each term for its size. The far field, the wet core and the grading around the layers
were measured to contribute below 1e-5 at the default sizes (``h_far = R_out/20``,
``h_wet = R/10``, grading 0.2) and are not part of the model.

Stretched elements: HHJ and Argyris keep their accuracy on layers of aspect ratio up to
~100 (the calibration's equal-DOF comparison), Morley does not (its slope error on
stretched cells is 10x its isotropic one at equal DOFs: it is meshed isotropically).
Re-measured on C1 (l* = R/103) at 1e-3: Morley on the HHJ layered mesh, 9.2e4 DOFs,
phi -2.8e-3 (T_I 8e-5); Morley isotropic at 1.5 l*, 9.5e4 DOFs, phi -2.1e-3 (T_I 2.3e-4):
no gain from the layers for Morley.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

from fvkfem.errors import InputError

#: share of the tolerance given to each feature (the rest is margin for the measurement
#: floor of the analysis and for the features outside the model)
SHARES = {"tangential": 0.5, "radial": 0.25, "window": 0.25, "isotropic": 0.5,
          "isotropic_tangential": 0.25}


@dataclass(frozen=True)
class Term:
    """One feature's error ``C x^p`` (x = h / l)."""

    C: float
    p: float

    def error(self, x: float) -> float:
        return self.C * x ** self.p

    def size_for(self, target: float) -> float:
        """The largest x with ``C x^p <= target``."""
        return (target / self.C) ** (1.0 / self.p)


@dataclass(frozen=True)
class ElementModel:
    """Calibrated error terms of one plate element (see the module docstring).

    ``layered``: stretched layers along the contact lines (else the isotropic rule);
    ``x_max``/``x_min``: bounds of the sizes the rules may choose (the calibrated range).
    """

    layered: bool
    tangential: Term
    radial: Optional[Term] = None
    isotropic: Optional[Term] = None
    window: Term = Term(9.6e-4, 4.7)
    growth: float = 1.35
    band: float = 2.0
    x_min: float = 0.1
    x_max: float = 4.0


#: per element, fitted on the calibration scenes (validation/mesh_tolerance_calibration):
#: the largest excess over the base error, over T_I, T_O, w(0), phi and the scenes
#: (phi dominates the tangential, radial and isotropic terms, w(0) the chord error); p from
#: the fits. Layered: raised by the sweeps of a small scene (l* = R/40, R_out = 4 R: phi
#: moved by 2.05e-2 at 48 around / h0 = 2 l*, 2.3e-3 at 96 around, 1.7e-3 at h0 = l*;
#: tangential C = 2.05e-2 / (2 pi/48)^2 = 1.2, radial 2.05e-2 / 2^4 = 1.3e-3) -- a scene
#: whose wet phi window is capped by the analysis, so conservative elsewhere (the
#: verification's errors are 4 to 50 times below the tolerance). Morley: phi on the
#: scenes C1 (l* = R/103) and V4 (R/178): -4.3e-3 / -5.1e-3 at 3 l*, -2.1e-3 / -1.8e-3 at
#: 1.5 l* (C = 2.13e-3 / 1.5^1.5 = 1.16e-3; 3 l* is above C1's window cap at the largest
#: tolerance, 2.5 l*, a size the sizing does not build there)
MODELS: dict[str, ElementModel] = {
    "hhj": ElementModel(layered=True, tangential=Term(1.2, 2.0), radial=Term(1.3e-3, 4.0),
                        x_max=2.0),
    "argyris": ElementModel(layered=True, tangential=Term(1.2, 2.0),
                            radial=Term(1.3e-3, 4.0), x_max=2.0),
    "morley": ElementModel(layered=False, tangential=Term(0.05, 2.0),
                           isotropic=Term(1.2e-3, 1.5), x_max=3.0),
}


@dataclass(frozen=True)
class ContactRule:
    """Sizes of one contact line (or edge) for a tolerance, in units of R and l*.

    Layered: ``n_theta`` elements around, first layer ``h0_over_ell`` l*, ``growth``.
    Isotropic: ``h_over_ell`` l* at the line, in a band of ``band_over_ell`` l*; the
    tangential rule still caps the size along the line at ``h_t_over_R`` R.
    Both: the size across the line is also at most ``h_over_window`` times the analysis'
    window max(2 l*, 0.02 R) (:meth:`across`).
    """

    layered: bool
    h_t_over_R: float
    h_over_window: float = 1.0
    n_theta: int = 0
    h0_over_ell: float = 0.0
    growth: float = 1.0
    h_over_ell: float = 0.0
    band_over_ell: float = 0.0

    def across(self, ell: float, radius: float) -> float:
        """The size across the line (first layer, or the isotropic size) for a layer of
        width ``ell`` on a circle of ``radius``."""
        x = self.h0_over_ell if self.layered else self.h_over_ell
        return min(x * ell, self.window_cap(ell, radius))

    def window_cap(self, ell: float, radius: float) -> float:
        """The largest size across the line that the rule makes: ``h_over_window`` times
        the analysis' window max(2 l*, 0.02 R)."""
        return self.h_over_window * max(2.0 * ell, 0.02 * radius)


def element_model(element: str) -> ElementModel:
    try:
        return MODELS[element.lower()]
    except KeyError:
        raise InputError(f"no error model for element {element!r}",
                         path="discretization.element", value=element,
                         allowed=", ".join(MODELS)) from None


def contact_rule(element: str, tolerance: float) -> ContactRule:
    """The sizes that meet ``tolerance`` for ``element`` (module docstring)."""
    if not (math.isfinite(tolerance) and 0 < tolerance < 1):
        raise InputError(f"tolerance must be in (0, 1), got {tolerance}",
                         path="discretization.tolerance", value=tolerance, allowed="(0, 1)")
    m = element_model(element)
    x_w = m.window.size_for(SHARES["window"] * tolerance)
    share_t = SHARES["tangential" if m.layered else "isotropic_tangential"]
    x_t = min(m.tangential.size_for(share_t * tolerance), 2 * math.pi / 16)
    n = 4 * math.ceil(2 * math.pi / x_t / 4 - 1e-9)
    if m.layered:
        x_r = min(max(m.radial.size_for(SHARES["radial"] * tolerance), m.x_min), m.x_max)
        return ContactRule(True, 2 * math.pi / n, h_over_window=x_w, n_theta=n,
                           h0_over_ell=x_r, growth=m.growth)
    x_c = min(max(m.isotropic.size_for(SHARES["isotropic"] * tolerance), m.x_min), m.x_max)
    return ContactRule(False, 2 * math.pi / n, h_over_window=x_w, h_over_ell=x_c,
                       band_over_ell=m.band)


def layer_count(h0: float, h_t: float, growth: float) -> int:
    """Layers from ``h0`` growing by ``growth`` until a layer is as thick as ``h_t``."""
    if h_t <= h0:
        return 1
    return max(1, math.ceil(math.log(h_t / h0) / math.log(growth) - 1e-9))
