"""Fast evaluation of a P2 Lagrange field at many points of a triangle mesh.

skfem's ``Basis.probes`` locates points by brute force (seconds for 10⁴ points on a
10⁵-element mesh). Here: a k-d tree of element centroids proposes candidate elements,
barycentric coordinates pick the containing one, and the P2 shape functions

    vertex i: λ_i (2λ_i − 1),   edge (i, j): 4 λ_i λ_j

are evaluated directly (edge order of skfem's ElementTriP2: (0,1), (1,2), (0,2)).

:func:`deflection_sampler` caches one sampler per problem (its conforming companion E w);
:func:`state_sampler` samples a state on the full sheet, a cyclic sector included.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from scipy.spatial import cKDTree


class P2Sampler:
    """Evaluate P2 DOF vectors of ``basis`` (an skfem CellBasis with ElementTriP2)."""

    def __init__(self, basis, k: int = 16, outside: float = 0.0):
        """``outside``: a point outside the mesh is evaluated in (extrapolated from) the
        element whose smallest barycentric coordinate is largest, if that is at least
        ``-outside`` (points of another mesh of the same curved boundary, whose chords
        differ); 0: such points raise ValueError."""
        self.outside = float(outside)
        mesh = basis.mesh
        self.p, self.t = mesh.p, mesh.t
        self.dofs = basis.element_dofs  # (6, ne)
        self.tree = cKDTree(self.p[:, self.t].mean(axis=1).T)
        self.k = min(k, self.t.shape[1])
        P = self.p[:, self.t]  # (2, 3, ne)
        a, b, c = P[:, 0], P[:, 1], P[:, 2]
        self.a = a
        det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
        self.inv = np.array([[c[1] - a[1], -(c[0] - a[0])],
                             [-(b[1] - a[1]), b[0] - a[0]]]) / det  # (2, 2, ne)
        self._cache: tuple | None = None

    def locate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Element index and barycentric coordinates (3, n) of points x (2, n)."""
        x = np.asarray(x, float)
        key = (x.shape, hash(x.tobytes()))
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1], self._cache[2]
        n = x.shape[1]
        elem = -np.ones(n, dtype=np.int64)
        lam = np.zeros((3, n))
        best = np.full(n, -np.inf)
        todo = np.arange(n)
        k = self.k
        while True:   # graded meshes: the containing element's centroid may not be near
            self._best_of(x[:, todo], self.tree.query(x[:, todo].T, k=k)[1],
                          todo, elem, lam, best)
            todo = todo[best[todo] < -1e-8]
            if todo.size == 0 or k >= min(256, self.t.shape[1]):
                break
            k = min(4 * k, 256, self.t.shape[1])
        for i in todo:                      # the rest by brute force over all elements
            d = x[:, i:i + 1] - self.a
            l1 = self.inv[0, 0] * d[0] + self.inv[0, 1] * d[1]
            l2 = self.inv[1, 0] * d[0] + self.inv[1, 1] * d[1]
            score = np.minimum(np.minimum(1.0 - l1 - l2, l1), l2)
            e = int(np.argmax(score))
            if score[e] > best[i]:
                best[i], elem[i] = score[e], e
                lam[:, i] = (1.0 - l1[e] - l2[e], l1[e], l2[e])
        todo = todo[best[todo] < -max(1e-8, self.outside)]
        if todo.size:
            raise ValueError(f"{todo.size} sample point(s) lie outside the mesh")
        self._cache = (key, elem, lam)
        return elem, lam

    def _best_of(self, x: np.ndarray, cand: np.ndarray, idx: np.ndarray, elem: np.ndarray,
                 lam: np.ndarray, best: np.ndarray) -> None:
        """Among the candidate elements ``cand`` (n, k) of the points ``x`` (2, n), keep for
        each the one whose smallest barycentric coordinate is largest (>= 0: inside);
        written into elem/lam/best at ``idx``."""
        cand = np.atleast_2d(cand)
        if cand.shape[0] != x.shape[1]:
            cand = cand.T
        for j in range(cand.shape[1]):
            e = cand[:, j]
            d = x - self.a[:, e]
            l1 = self.inv[0, 0, e] * d[0] + self.inv[0, 1, e] * d[1]
            l2 = self.inv[1, 0, e] * d[0] + self.inv[1, 1, e] * d[1]
            l0 = 1.0 - l1 - l2
            score = np.minimum(np.minimum(l0, l1), l2)  # >= 0 inside
            better = score > best[idx]
            sel = idx[better]
            best[sel] = score[better]
            elem[sel] = e[better]
            lam[:, sel] = np.vstack([l0, l1, l2])[:, better]

    def __call__(self, values: np.ndarray, x: np.ndarray) -> np.ndarray:
        elem, lam = self.locate(x)
        l0, l1, l2 = lam
        N = np.vstack([l0 * (2 * l0 - 1), l1 * (2 * l1 - 1), l2 * (2 * l2 - 1),
                       4 * l0 * l1, 4 * l1 * l2, 4 * l0 * l2])  # (6, n)
        return np.sum(N * values[self.dofs[:, elem]], axis=0)


_SAMPLERS: "dict[int, tuple[object, P2Sampler]]" = {}


def deflection_sampler(problem):
    """A cached ``w(x_state, points)`` for an FvKProblem (its conforming companion E w)."""
    key = id(problem)
    hit = _SAMPLERS.get(key)
    if hit is None or hit[0] is not problem:
        hit = (problem, P2Sampler(problem.spaces.basis_c))
        _SAMPLERS.clear()
        _SAMPLERS[key] = hit
    s = hit[1]
    return lambda x, pts: s(problem.w_conforming(x), pts)


def state_sampler(problem, x: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """w(points) of the state ``x`` on the full sheet (points (2, n), problem units).

    On a cyclic sector (``problem.periodic``) points are rotated into the sector first:
    w is invariant under the sector rotation, so the full sheet is sampled.
    """
    wat = deflection_sampler(problem)
    per = getattr(problem, "periodic", None)
    if per is None:
        return lambda p: wat(x, p)
    alpha = float(per.angle)

    def f(p):
        th = np.mod(np.arctan2(p[1], p[0]), alpha)
        r = np.hypot(p[0], p[1])
        q = np.vstack([r * np.cos(th), r * np.sin(th)])
        return wat(x, q)
    return f
