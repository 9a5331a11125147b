"""Fourier-mode stability of an axisymmetric FvK state: one 1D eigenproblem per m.

About an axisymmetric state (w₀(r), N_rr(r), N_θθ(r)) the second variation of the FvK
energy Π = ∫ ½N:ε + ½M:∇∇w separates by azimuthal wavenumber m. With

    δw = f(r) cos mθ,  δu_r = g(r) cos mθ,  δu_θ = h(r) sin mθ   (m = 0: δu_θ = h(r)),

the polar strain and curvature perturbations are

    A  = δε_rr       = g' + w₀' f'
    B  = δε_θθ       = (g + m h)/r
    Γ  = 2δε_rθ      = −m g/r + h' − h/r − m w₀' f/r
    κ_rr = f'',  κ_θθ = f'/r − m² f/r²,  2κ_rθ = −2m (f'/r − f/r²)

and (the θ-integral ∫cos² = ∫sin² = π is common to both forms and dropped)

    Q_m = ∫ [ εᵀ C ε + N_rr f'² + N_θθ m² f²/r² + κᵀ D κ ] r dr,
    M_m = ∫ (f² + g² + h²) r dr,

C = Y/(1−ν²)·[[1,ν,0],[ν,1,0],[0,0,(1−ν)/2]] acting on (A, B, Γ), D the same with the
bending modulus on (κ_rr, κ_θθ, 2κ_rθ). Q_m = xᵀK_m x is exactly the 2D tangent's
quadratic form restricted to mode m, and M_m its L² mass: the 2D tangent's lowest
eigenvalues (K x = λ M x) are the union over m of these, m ≠ 0 twice (cos and sin).

Discretisation: Hermite cubic f (C¹), quadratic Lagrange g, h, on a graded r-mesh.
Regularity at r = 0: m = 0: f'(0) = g(0) = h(0) = 0; m = 1: f(0) = 0, g(0) + h(0) = 0;
m ≥ 2: f = f' = g = h = 0. Outer edge: f = 0 (w = 0), f' = 0 if the slope is clamped,
g = h = 0 if the in-plane edge is clamped (load control: free). An inner free edge
(annulus) has no constraint. Dead loads add nothing to the second variation.

The lowest eigenvalue is found robustly: Sylvester's law of inertia (the number of
negative pivots of an LDLᵀ-like factorisation of K − σM, here an unpivoted sparse LU of
the banded matrix) brackets the spectrum, then shift-invert Lanczos refines it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fvkfem.errors import ConvergenceError

Profile = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class AxisymmetricState:
    """An axisymmetric base state in consistent units (e.g. lengths / R, stresses / T*).

    ``N_rr``, ``N_tt`` and ``dw`` (= w₀') are callables of r; ``Y`` the stretching and
    ``D`` the bending modulus in the same units; ``breakpoints`` are radii where the mesh
    must have a node and be fine (contact lines), with local sizes ``h_break``.
    """

    N_rr: Profile
    N_tt: Profile
    dw: Profile
    Y: float
    D: float
    nu: float
    r_out: float
    r_in: float = 0.0
    inplane_outer: str = "clamped"  # clamped | load
    slope_outer: str = "free"  # free | clamped
    breakpoints: tuple[float, ...] = ()
    h_break: tuple[float, ...] = ()


@dataclass(frozen=True)
class ModeResult:
    m: int
    eigenvalues: np.ndarray  # lowest few, ascending
    eigenvectors: np.ndarray  # columns, full DOF layout (see RadialMesh)

    @property
    def lambda_min(self) -> float:
        return float(self.eigenvalues[0])


@dataclass
class FourierStability:
    """Per-m lowest eigenvalues; ``critical_m`` = argmin λ_min; stable if all > 0."""

    modes: list[ModeResult]
    mesh: "RadialMesh"
    zero_tol: float = 0.0
    notes: list[str] = field(default_factory=list)

    @property
    def lambda_min(self) -> np.ndarray:
        return np.array([md.lambda_min for md in self.modes])

    @property
    def critical_m(self) -> int:
        return int(self.modes[int(np.argmin(self.lambda_min))].m)

    @property
    def stable(self) -> bool:
        return bool(np.all(self.lambda_min > self.zero_tol))

    def to_dict(self) -> dict:
        return {"critical_m": self.critical_m, "stable": self.stable,
                "modes": [{"m": md.m, "lambda_min": md.lambda_min} for md in self.modes],
                "notes": list(self.notes)}


# ---------------------------------------------------------------------------- mesh
def graded_nodes(r0: float, r1: float, breakpoints: Sequence[float] = (),
                 h_break: Sequence[float] = (), h_max: float | None = None,
                 growth: float = 1.15, h_edge: float | None = None) -> np.ndarray:
    """Nodes on [r0, r1], size h(r) = min(h_max, min_i h_i + (growth−1)|r − b_i|).

    Sizes grow geometrically away from each breakpoint b_i (and from the ends when
    ``h_edge`` is given); every breakpoint is a node.
    """
    h_max = h_max or (r1 - r0) / 40
    pts = [(b, hb) for b, hb in zip(breakpoints, h_break) if r0 < b < r1]
    if h_edge is not None:
        pts += [(r0, h_edge), (r1, h_edge)]

    def size(r: float) -> float:
        h = h_max
        for b, hb in pts:
            h = min(h, hb + (growth - 1.0) * abs(r - b))
        return h

    segs = [r0] + sorted(b for b, _ in pts if r0 < b < r1) + [r1]
    nodes = [r0]
    for a, b in zip(segs[:-1], segs[1:]):
        xs = [a]
        while xs[-1] < b:
            xs.append(xs[-1] + size(xs[-1]))
        xs = np.array(xs)
        # rescale so the segment ends exactly at b
        xs = a + (xs - a) * (b - a) / (xs[-1] - a)
        nodes.extend(xs[1:])
    return np.unique(np.array(nodes))


_GX, _GW = np.polynomial.legendre.leggauss(6)
_GX, _GW = 0.5 * (_GX + 1.0), 0.5 * _GW


@dataclass
class RadialMesh:
    """Nodes and DOF numbering: f (value, slope) per node, then g and h (P2)."""

    nodes: np.ndarray

    def __post_init__(self) -> None:
        self.ne = len(self.nodes) - 1
        self.nn = len(self.nodes)
        self.nf = 2 * self.nn
        self.np2 = 2 * self.ne + 1
        self.ndof = self.nf + 2 * self.np2
        e = np.arange(self.ne)
        self.f_dofs = np.stack([2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3], axis=1)
        self.g_dofs = self.nf + np.stack([2 * e, 2 * e + 1, 2 * e + 2], axis=1)
        self.h_dofs = self.g_dofs + self.np2
        self.h = np.diff(self.nodes)
        self.rq = self.nodes[:-1, None] + self.h[:, None] * _GX[None, :]
        self.wq = self.h[:, None] * _GW[None, :]
        xi, h = _GX[None, :], self.h[:, None]
        one = np.ones_like(self.rq)
        # Hermite cubic: values, d/dr, d²/dr²  -> shape (ne, nq, 4)
        self.H = np.stack([one * (1 - 3 * xi**2 + 2 * xi**3), h * (xi - 2 * xi**2 + xi**3),
                           one * (3 * xi**2 - 2 * xi**3), h * (-xi**2 + xi**3)], axis=2)
        self.dH = np.stack([one * (-6 * xi + 6 * xi**2) / h, one * (1 - 4 * xi + 3 * xi**2),
                            one * (6 * xi - 6 * xi**2) / h, one * (-2 * xi + 3 * xi**2)], axis=2)
        self.ddH = np.stack([one * (-6 + 12 * xi) / h**2, one * (-4 + 6 * xi) / h,
                             one * (6 - 12 * xi) / h**2, one * (-2 + 6 * xi) / h], axis=2)
        self.P = np.stack([one * (1 - xi) * (1 - 2 * xi), one * 4 * xi * (1 - xi),
                           one * xi * (2 * xi - 1)], axis=2)
        self.dP = np.stack([one * (4 * xi - 3) / h, one * (4 - 8 * xi) / h,
                            one * (4 * xi - 1) / h], axis=2)
        self.dofs = np.concatenate([self.f_dofs, self.g_dofs, self.h_dofs], axis=1)
        mid = 0.5 * (self.nodes[:-1] + self.nodes[1:])
        rp2 = np.empty(self.np2)
        rp2[0::2], rp2[1::2] = self.nodes, mid
        #: radius each DOF sits at (orders DOFs into a banded matrix)
        self.dof_r = np.concatenate([np.repeat(self.nodes, 2), rp2, rp2])

    def sample(self, x: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(f, g, h) of DOF vector x at radii r (piecewise, by element)."""
        r = np.asarray(r, float)
        e = np.clip(np.searchsorted(self.nodes, r, side="right") - 1, 0, self.ne - 1)
        xi = (r - self.nodes[e]) / self.h[e]
        h = self.h[e]
        Hv = np.stack([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3),
                       3 * xi**2 - 2 * xi**3, h * (-xi**2 + xi**3)], axis=1)
        Pv = np.stack([(1 - xi) * (1 - 2 * xi), 4 * xi * (1 - xi), xi * (2 * xi - 1)], axis=1)
        f = np.sum(Hv * x[self.f_dofs[e]], axis=1)
        g = np.sum(Pv * x[self.g_dofs[e]], axis=1)
        hh = np.sum(Pv * x[self.h_dofs[e]], axis=1)
        return f, g, hh


# ---------------------------------------------------------------------------- assembly
def _assemble(mesh: RadialMesh, blocks: np.ndarray) -> sp.csr_matrix:
    """Sum element matrices (ne, 10, 10) into a sparse matrix."""
    d = mesh.dofs
    rows = np.repeat(d[:, :, None], d.shape[1], axis=2)
    cols = np.repeat(d[:, None, :], d.shape[1], axis=1)
    return sp.csr_matrix((blocks.ravel(), (rows.ravel(), cols.ravel())),
                         shape=(mesh.ndof, mesh.ndof))


def mode_matrices(state: AxisymmetricState, mesh: RadialMesh, m: int
                  ) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Stiffness K_m (second variation) and L² mass M_m on the full DOF layout."""
    r, wq = mesh.rq, mesh.wq
    Nrr, Ntt, dw = state.N_rr(r), state.N_tt(r), state.dw(r)
    nu = state.nu
    ne, nq = r.shape
    Z4, Z3 = np.zeros((ne, nq, 4)), np.zeros((ne, nq, 3))
    H, dH, ddH, P, dP = mesh.H, mesh.dH, mesh.ddH, mesh.P, mesh.dP
    rr = r[:, :, None]
    # linear maps from local dofs (f:4, g:3, h:3) to strain/curvature components
    A = np.concatenate([dw[:, :, None] * dH, dP, Z3], axis=2)
    B = np.concatenate([Z4, P / rr, m * P / rr], axis=2)
    G = np.concatenate([-m * dw[:, :, None] * H / rr, -m * P / rr, dP - P / rr], axis=2)
    Krr = np.concatenate([ddH, Z3, Z3], axis=2)
    Ktt = np.concatenate([dH / rr - m * m * H / rr**2, Z3, Z3], axis=2)
    Krt = np.concatenate([-2 * m * (dH / rr - H / rr**2), Z3, Z3], axis=2)
    Fp = np.concatenate([dH, Z3, Z3], axis=2)
    Fv = np.concatenate([m * H / rr, Z3, Z3], axis=2)
    cY = state.Y / (1 - nu**2)

    def quad(a, b, coef):
        return np.einsum("eq,eqi,eqj->eij", coef * r * wq, a, b)

    def sym(a, b, coef):
        t = quad(a, b, coef)
        return t + np.transpose(t, (0, 2, 1))

    Ke = (quad(A, A, cY) + quad(B, B, cY) + sym(A, B, cY * nu) + quad(G, G, cY * (1 - nu) / 2)
          + quad(Fp, Fp, Nrr) + quad(Fv, Fv, Ntt)
          + quad(Krr, Krr, state.D) + quad(Ktt, Ktt, state.D) + sym(Krr, Ktt, state.D * nu)
          + quad(Krt, Krt, state.D * (1 - nu) / 2))
    Fm = np.concatenate([H, Z3, Z3], axis=2)
    Gm = np.concatenate([Z4, P, Z3], axis=2)
    Hm = np.concatenate([Z4, Z3, P], axis=2)
    one = np.ones_like(r)
    Me = quad(Fm, Fm, one) + quad(Gm, Gm, one) + quad(Hm, Hm, one)
    K = _assemble(mesh, Ke)
    M = _assemble(mesh, Me)
    return (K + K.T) * 0.5, (M + M.T) * 0.5


def constraint_basis(state: AxisymmetricState, mesh: RadialMesh, m: int) -> sp.csr_matrix:
    """T with x_full = T x_free: regularity at r = 0 and the outer-edge conditions."""
    n = mesh.ndof
    fixed: set[int] = set()
    tie: dict[int, tuple[int, float]] = {}  # dof -> (master, factor)
    f0, fp0 = 0, 1
    g0, h0 = mesh.nf, mesh.nf + mesh.np2
    if state.r_in == 0.0:
        if m == 0:
            fixed |= {fp0, g0, h0}
        elif m == 1:
            fixed |= {f0}
            tie[h0] = (g0, -1.0)
        else:
            fixed |= {f0, fp0, g0, h0}
    fN, fpN = 2 * (mesh.nn - 1), 2 * (mesh.nn - 1) + 1
    gN, hN = mesh.nf + mesh.np2 - 1, mesh.nf + 2 * mesh.np2 - 1
    fixed.add(fN)
    if state.slope_outer == "clamped":
        fixed.add(fpN)
    if state.inplane_outer == "clamped":
        fixed |= {gN, hN}
    free = [i for i in range(n) if i not in fixed and i not in tie]
    col = {d: j for j, d in enumerate(free)}
    rows, cols, vals = [], [], []
    for d in free:
        rows.append(d), cols.append(col[d]), vals.append(1.0)
    for d, (master, fac) in tie.items():
        if master in col:
            rows.append(d), cols.append(col[master]), vals.append(fac)
    return sp.csr_matrix((vals, (rows, cols)), shape=(n, len(free)))


def rigid_modes(state: AxisymmetricState, mesh: RadialMesh, m: int) -> np.ndarray | None:
    """In-plane rigid motions of a load-controlled sheet in mode m (else None)."""
    if state.inplane_outer != "load":
        return None
    x = np.zeros(mesh.ndof)
    rp2 = mesh.dof_r[mesh.nf:mesh.nf + mesh.np2]
    if m == 1:  # translation: g = 1, h = −1
        x[mesh.nf:mesh.nf + mesh.np2] = 1.0
        x[mesh.nf + mesh.np2:] = -1.0
    elif m == 0:  # rotation: h = r
        x[mesh.nf + mesh.np2:] = rp2
    else:
        return None
    return x


def _inertia(A: sp.spmatrix) -> int:
    """Number of negative eigenvalues of symmetric banded A (unpivoted LU pivots)."""
    try:
        lu = spla.splu(sp.csc_matrix(A), permc_spec="NATURAL", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True})
    except RuntimeError:   # "Factor is exactly singular": a zero pivot, inertia undecided
        return -1
    d = lu.U.diagonal()
    if np.any(d == 0) or not np.all(np.isfinite(d)):
        return -1
    return int(np.sum(d < 0))


def lowest_modes(state: AxisymmetricState, mesh: RadialMesh, m: int, k: int = 2
                 ) -> ModeResult:
    """Lowest k eigenpairs of mode m (rigid motions of a load-controlled sheet removed)."""
    K, M = mode_matrices(state, mesh, m)
    T = constraint_basis(state, mesh, m)
    # order the free DOFs by radius: K, M become banded, so unpivoted LU has no fill
    free_r = (abs(T).T @ mesh.dof_r) / np.maximum(abs(T).sum(axis=0).A1, 1e-300)
    T = T[:, np.argsort(free_r, kind="stable")]
    Kr, Mr = (T.T @ K @ T).tocsc(), (T.T @ M @ T).tocsc()
    zero = rigid_modes(state, mesh, m)
    kk = k + (1 if zero is not None else 0)
    # eigenvalue scale of the w-modes: |N₀| m²/r² plus the bending term D m⁴/r⁴
    r_ref = max(state.r_out - state.r_in, 1e-300)
    n_ref = float(np.max(np.abs(state.N_rr(mesh.rq)))) + float(np.max(np.abs(state.N_tt(mesh.rq))))
    s0 = (n_ref * (1 + m * m) + state.D * (1 + m**4) / r_ref**2) / r_ref**2
    if _inertia(Kr) == 0:
        sigma = -1e-3 * s0  # spectrum positive: the nearest to a small negative shift
    else:  # bracket: move the shift below the whole spectrum, doubling
        sigma, tries = -s0, 0
        while _inertia(Kr - sigma * Mr) != 0:
            sigma *= 2.0
            tries += 1
            if tries > 80:
                raise ConvergenceError(f"m={m}: could not bracket the lowest eigenvalue",
                                       iterations=tries)
    try:
        vals, vecs = spla.eigsh(Kr, k=min(kk, Kr.shape[0] - 2), M=Mr, sigma=sigma,
                                which="LM", tol=1e-12)
    except spla.ArpackNoConvergence as exc:  # pragma: no cover
        raise ConvergenceError(f"m={m}: eigsh did not converge", iterations=None) from exc
    order = np.argsort(vals)
    vals, vecs = vals[order], T @ vecs[:, order]
    if zero is not None:
        Mz = M @ zero
        proj = np.abs(vecs.T @ Mz) / np.sqrt(np.einsum("ij,ij->j", vecs, M @ vecs) * (zero @ Mz))
        keep = proj < 0.99
        vals, vecs = vals[keep], vecs[:, keep]
    return ModeResult(m, vals[:k], vecs[:, :k])


def fourier_stability(state: AxisymmetricState, m_values: Sequence[int], *,
                      nodes: np.ndarray | None = None, k: int = 1,
                      h_max: float | None = None) -> FourierStability:
    """Lowest eigenvalue for each m in ``m_values`` (see the module docstring)."""
    if nodes is None:
        nodes = graded_nodes(state.r_in, state.r_out, state.breakpoints, state.h_break,
                             h_max=h_max)
    mesh = RadialMesh(np.asarray(nodes, float))
    modes = [lowest_modes(state, mesh, int(m), k=k) for m in m_values]
    scale = max(abs(md.lambda_min) for md in modes) or 1.0
    return FourierStability(modes, mesh, zero_tol=1e-9 * scale)


def neutral_parameter(make_state: Callable[[float], AxisymmetricState], m_values: Sequence[int],
                      bracket: tuple[float, float], *, nodes: np.ndarray | None = None,
                      xtol: float = 1e-8) -> tuple[float, int]:
    """The parameter p_c where the first mode turns unstable: min_m λ_min(m; p_c) = 0.

    ``make_state(p)`` builds the base state; ``bracket = (p_stable, p_unstable)``. Assumes
    each λ_min(m; p) is monotone in p (true for a load parameter that increases
    compression). Bisection keeps only the modes unstable at the current upper end, so
    after the first sweep over all m only a few modes are recomputed per step.
    Returns (p_c, critical m).
    """
    p_lo, p_hi = bracket
    cand = list(m_values)
    mesh_nodes = nodes

    def lams(p: float, ms: Sequence[int]) -> np.ndarray:
        return fourier_stability(make_state(p), ms, nodes=mesh_nodes).lambda_min

    lo_vals = lams(p_lo, cand)
    if np.any(lo_vals < 0):
        raise ValueError(f"bracket start p={p_lo:g} is already unstable")
    hi_vals = lams(p_hi, cand)
    if not np.any(hi_vals < 0):
        raise ValueError(f"bracket end p={p_hi:g} is stable for every m")
    cand = [m for m, v in zip(cand, hi_vals) if v < 0]
    while abs(p_hi - p_lo) > xtol * max(1.0, abs(p_hi)):
        p_mid = 0.5 * (p_lo + p_hi)
        vals = lams(p_mid, cand)
        if np.any(vals < 0):
            p_hi, cand = p_mid, [m for m, v in zip(cand, vals) if v < 0]
        else:
            p_lo = p_mid
    m_c = cand[int(np.argmin(lams(p_hi, cand)))]
    return 0.5 * (p_lo + p_hi), int(m_c)
