"""Finite-element spaces of the FvK problem: in-plane displacement u and deflection w.

Both bases live on the same mesh and share one quadrature rule, so fields interpolated
from u and from w can be combined point by point (``Spaces.quadrature``).

Pitfall handled here: scikit-fem's *global* elements (Morley, Argyris) cache per-mesh data
(an inverse Vandermonde matrix per element) on the element object. ``make_spaces`` builds a
fresh element object on every call, so never reuse ``Spaces.elem_w`` for another mesh.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from skfem import Basis, ElementTriMorley, ElementTriP1, ElementTriP2, ElementVector, MeshTri

from fvkfem.errors import InputError

#: deflection elements implemented in the energy/residual/tangent forms
W_ELEMENTS = ("morley", "argyris")


def _make_w_element(name: str):
    """A *fresh* element object for w (never cache or share these)."""
    name = name.lower()
    if name == "morley":
        return ElementTriMorley()
    if name == "argyris":
        from skfem import ElementTriArgyris
        return ElementTriArgyris()
    raise InputError(f"unknown deflection element {name!r}", path="discretization.element",
                     value=name, allowed="morley | argyris")


def _make_u_element(degree: int):
    if degree == 2:
        return ElementVector(ElementTriP2())
    if degree == 1:
        return ElementVector(ElementTriP1())
    raise InputError(f"in-plane degree {degree} not supported", path="discretization.u_degree",
                     value=degree, allowed="1 | 2")


@dataclass
class Spaces:
    """The two bases (u: vector Lagrange, w: plate element) on one mesh.

    Attributes
    ----------
    mesh, basis_u, basis_w, elem_w_name
    Nu, Nw : number of u and w DOFs; the full state vector is ``[u (Nu), w (Nw)]``.
    intorder : quadrature order used by both bases.
    """

    mesh: MeshTri
    basis_u: Basis
    basis_w: Basis
    elem_w_name: str
    u_degree: int
    intorder: int
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def Nu(self) -> int:
        return self.basis_u.N

    @property
    def Nw(self) -> int:
        return self.basis_w.N

    @property
    def N(self) -> int:
        return self.Nu + self.Nw

    @property
    def quadrature(self):
        return self.basis_w.quadrature

    def new_w_element(self):
        """A fresh w element (for extra bases on *this* mesh, e.g. facet bases)."""
        return _make_w_element(self.elem_w_name)

    def new_u_element(self):
        return _make_u_element(self.u_degree)

    def w_vertex_dofs(self) -> np.ndarray:
        """Global w DOF holding the value at every mesh vertex (Morley/Argyris: 'u')."""
        return np.asarray(self.basis_w.nodal_dofs[0], dtype=np.int64)


def make_spaces(mesh: MeshTri, element: str = "morley", u_degree: int = 2,
                intorder: int | None = None) -> Spaces:
    """Build fresh u and w bases on ``mesh`` with a shared quadrature rule.

    ``intorder`` defaults to 4 for Morley (exact for the quartic membrane energy of
    P2 u / quadratic w) and 8 for Argyris (quintic w: |grad w|^4 is degree 16, so 8 is
    not exact for the nonlinear terms; 8 is a compromise, exact for the bending energy).
    """
    if not isinstance(mesh, MeshTri):
        raise InputError("mesh must be a skfem.MeshTri", path="mesh", value=type(mesh).__name__,
                         allowed="MeshTri")
    name = element.lower()
    if intorder is None:
        intorder = 4 if name == "morley" else 8
    basis_w = Basis(mesh, _make_w_element(name), intorder=intorder)
    basis_u = Basis(mesh, _make_u_element(u_degree), quadrature=basis_w.quadrature)
    return Spaces(mesh=mesh, basis_u=basis_u, basis_w=basis_w, elem_w_name=name,
                  u_degree=u_degree, intorder=intorder)
