"""Stability of an equilibrium: lowest eigenpairs of the tangent stiffness.

Solves K φ = λ M φ for the few algebraically lowest λ with ARPACK shift-invert
(``scipy.sparse.linalg.eigsh``, mode ``normal`` about a shift σ below the spectrum of
interest), M symmetric positive definite (an L² mass matrix makes λ mesh-independent).
λ < 0 beyond known zero modes means unstable.

Eigenvalues are grouped into multiplets (relative gap below ``cluster_tol``): by the
rotational symmetry of an axisymmetric state, every azimuthal mode m ≠ 0 appears twice
(cos mθ and sin mθ). Each eigenvector can be labelled by a caller-supplied
``classify(vector) -> (m, purity)`` (the FEM side samples w on circles).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fvkfem.errors import ConvergenceError


@dataclass(frozen=True)
class Mode:
    """One eigenpair, optionally labelled with its azimuthal wavenumber."""

    value: float
    vector: np.ndarray
    m: int | None = None
    purity: float | None = None


@dataclass(frozen=True)
class Multiplet:
    """Eigenvalues equal within tolerance; ``modes`` sorted by value."""

    value: float
    modes: tuple[Mode, ...]

    @property
    def multiplicity(self) -> int:
        return len(self.modes)

    @property
    def m(self) -> int | None:
        ms = {md.m for md in self.modes}
        return ms.pop() if len(ms) == 1 else None


@dataclass
class StabilityResult:
    """Lowest eigenpairs and their interpretation."""

    modes: list[Mode]
    multiplets: list[Multiplet]
    zero_modes: list[Mode] = field(default_factory=list)
    shift: float = 0.0
    zero_tol: float = 0.0

    @property
    def lambda_min(self) -> float:
        """Lowest eigenvalue that is not a known zero mode."""
        vals = [md.value for md in self.modes if not any(md is z for z in self.zero_modes)]
        return float(min(vals)) if vals else float("nan")

    @property
    def stable(self) -> bool:
        return self.lambda_min > self.zero_tol

    @property
    def critical(self) -> Multiplet | None:
        """The lowest multiplet that is not a zero mode."""
        for mp in self.multiplets:
            if not any(md is z for md in mp.modes for z in self.zero_modes):
                return mp
        return None


def lowest_eigenpairs(K: sp.spmatrix, M: sp.spmatrix | None = None, k: int = 8,
                      shift: float | None = None, tol: float = 1e-10,
                      maxiter: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """k algebraically lowest eigenpairs of K φ = λ M φ near ``shift`` (shift-invert).

    The default shift is −10⁻³·(mean |diag K| / mean diag M): slightly below zero, close to
    the physical spectrum (a far shift costs many more iterations).
    """
    K = sp.csc_matrix(K)
    n = K.shape[0]
    Mm = sp.identity(n, format="csc") if M is None else sp.csc_matrix(M)
    if shift is None:
        scale = np.mean(np.abs(K.diagonal())) / max(np.mean(np.abs(Mm.diagonal())), 1e-300)
        shift = -1e-3 * scale
    k = min(k, n - 2)
    try:
        vals, vecs = spla.eigsh(K, k=k, M=Mm, sigma=shift, which="LM", tol=tol,
                                maxiter=maxiter)
    except spla.ArpackNoConvergence as exc:
        raise ConvergenceError("eigsh (shift-invert) did not converge",
                               iterations=maxiter, residual=None,
                               converged=len(exc.eigenvalues)) from exc
    order = np.argsort(vals)
    return vals[order], vecs[:, order]


def group_multiplets(modes: Sequence[Mode], cluster_tol: float = 1e-6,
                     scale: float | None = None) -> list[Multiplet]:
    """Group sorted modes whose eigenvalues differ by less than cluster_tol·scale."""
    if not modes:
        return []
    vals = np.array([md.value for md in modes])
    scale = scale if scale is not None else max(np.max(np.abs(vals)), 1e-300)
    groups: list[list[Mode]] = [[modes[0]]]
    for md in modes[1:]:
        if abs(md.value - groups[-1][-1].value) <= cluster_tol * scale:
            groups[-1].append(md)
        else:
            groups.append([md])
    return [Multiplet(float(np.mean([g.value for g in grp])), tuple(grp)) for grp in groups]


def analyse_stability(K: sp.spmatrix, M: sp.spmatrix | None = None, *, k: int = 8,
                      shift: float | None = None,
                      classify: Callable[[np.ndarray], tuple[int, float]] | None = None,
                      zero_space: np.ndarray | None = None, zero_tol: float | None = None,
                      cluster_tol: float = 1e-6) -> StabilityResult:
    """Lowest eigenpairs of (K, M), labelled, grouped, with zero modes identified.

    ``zero_space`` (n × z) spans known zero modes (e.g. in-plane rigid motions of a
    load-controlled sheet); a computed mode whose M-projection onto it exceeds 0.99 and
    whose |λ| <= zero_tol is reported as a zero mode, not as an instability.
    """
    vals, vecs = lowest_eigenpairs(K, M, k=k, shift=shift)
    scale = float(np.max(np.abs(vals))) if len(vals) else 1.0
    ztol = zero_tol if zero_tol is not None else 1e-8 * max(scale, 1e-300)
    modes = []
    for i in range(len(vals)):
        m, purity = classify(vecs[:, i]) if classify else (None, None)
        modes.append(Mode(float(vals[i]), vecs[:, i], m, purity))
    zero: list[Mode] = []
    if zero_space is not None and zero_space.size:
        Mm = sp.identity(K.shape[0]) if M is None else M
        Z = np.asarray(zero_space)
        G = Z.T @ (Mm @ Z)
        for md in modes:
            c = np.linalg.solve(G, Z.T @ (Mm @ md.vector))
            proj = (Z @ c) @ (Mm @ (Z @ c)) / (md.vector @ (Mm @ md.vector))
            if abs(md.value) <= ztol and proj > 0.99:
                zero.append(md)
    return StabilityResult(modes, group_multiplets(modes, cluster_tol, scale), zero,
                           shift if shift is not None else float("nan"), ztol)
