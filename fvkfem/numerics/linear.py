"""Sparse direct linear backends with automatic selection.

Backends (``LinearSolver(backend=...)``):
  'pardiso'  MKL PARDISO through pypardiso, real symmetric indefinite (mtype -2, upper
             triangle): reuses the symbolic analysis (ordering) while the sparsity pattern
             stays the same (phase 22 instead of 12) and reports the inertia
             (numbers of positive / negative pivots) of the factorised matrix.
  'umfpack'  scipy spsolve/splu with scikit-umfpack, when installed
  'splu'     scipy SuperLU (always available)
  'auto'     pardiso if importable, else umfpack, else splu.
The tangent of the FvK problem contains the fourth-order bending block: never use AMG
(pyamg) on it; only direct solvers live here.

A ``Factorization`` from a pardiso solver is valid until the next ``factorize`` call on
the same ``LinearSolver`` (one PARDISO handle per solver); create several solvers to keep
several factorisations.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fvkfem.errors import NumericalError


def _preset_mkl_path() -> None:
    """Point pypardiso to mkl_rt directly (its own search globs sys.prefix recursively)."""
    import glob
    import os
    import sys
    if "PYPARDISO_MKL_RT" in os.environ:
        return
    for pat in (f"{sys.prefix}/lib/libmkl_rt.so*", f"{sys.prefix}/lib/libmkl_rt*.dylib"):
        hits = sorted(glob.glob(pat), key=len)
        if hits:
            os.environ["PYPARDISO_MKL_RT"] = hits[0]
            return


def available_backends() -> list[str]:
    out = []
    _preset_mkl_path()
    try:
        import pypardiso  # noqa: F401
        out.append("pardiso")
    except Exception:  # pragma: no cover - depends on the machine
        pass
    try:
        import scikits.umfpack  # noqa: F401
        out.append("umfpack")
    except Exception:
        pass
    out.append("splu")
    return out


@dataclass
class Factorization:
    """A factorised matrix: ``solve(b)``; ``inertia`` = (n_pos, n_neg) or None."""

    backend: str
    n: int
    _solve: object
    inertia: tuple[int, int] | None = None
    time_factor: float = 0.0
    info: dict = field(default_factory=dict)

    def solve(self, b: np.ndarray) -> np.ndarray:
        x = self._solve(np.asarray(b, dtype=float))
        if not np.all(np.isfinite(x)):
            raise NumericalError("linear solve produced non-finite values (singular matrix?)",
                                 backend=self.backend)
        return x


class _Pardiso:
    """Thin stateful wrapper of pypardiso.PyPardisoSolver for symmetric matrices."""

    def __init__(self):
        import os

        import pypardiso
        # pypardiso globs sys.prefix recursively for mkl_rt on *every* construction
        # (~1.7 s); remember the library found the first time for this process.
        self.solver = pypardiso.PyPardisoSolver(mtype=-2)
        name = getattr(self.solver.libmkl, "_name", None)
        if name and "PYPARDISO_MKL_RT" not in os.environ:
            os.environ["PYPARDISO_MKL_RT"] = name
        # iparm(11)=1 symmetric scaling; iparm(13)=0 no weighted matching (2x faster analysis)
        self.solver.set_iparm(1, 1)
        self.solver.set_iparm(11, 1)
        self.solver.set_iparm(13, 0)
        self.pattern = None
        self.A = None
        self.n_symbolic = 0
        self.perturbed = 0
        # MKL keeps PARDISO's factors until told otherwise (measured: ~88 MB per discarded
        # solver at 1.6e5 unknowns); release them when this wrapper is collected
        import weakref

        weakref.finalize(self, _pardiso_free, self.solver)

    def factorize(self, A: sp.spmatrix):
        C = sp.triu(A, format="coo")
        n = A.shape[0]
        ar = np.arange(n)
        # PARDISO needs every diagonal entry in the pattern: add explicit (zero) diagonal
        U = sp.csr_matrix((np.concatenate([C.data, np.zeros(n)]),
                           (np.concatenate([C.row, ar]), np.concatenate([C.col, ar]))),
                          shape=A.shape)
        U.sort_indices()
        pattern = (U.shape, U.indptr.tobytes().__hash__(), U.indices.tobytes().__hash__())
        s = self.solver
        s._check_A(U)
        b = np.zeros((U.shape[0], 1))
        if pattern == self.pattern:
            s.set_phase(22)
        else:
            s.set_phase(12)
            self.n_symbolic += 1
        s._call_pardiso(U, b)
        self.pattern = pattern
        self.A = U
        npos, nneg = int(s.get_iparm(22)), int(s.get_iparm(23))
        # iparm(14): pivots PARDISO perturbed to factorise a (numerically) singular matrix;
        # the inertia and the solution are then those of a perturbed matrix
        self.perturbed = int(s.get_iparm(14))
        return (npos, nneg)

    def solve(self, b):
        s = self.solver
        s.set_phase(33)
        bb = np.asfortranarray(b.reshape(b.shape[0], -1))
        x = s._call_pardiso(self.A, bb)
        return x.reshape(b.shape)


def _pardiso_free(solver) -> None:
    try:
        solver.free_memory(everything=True)
    except Exception:   # pragma: no cover - interpreter shutdown, library already gone
        pass


class LinearSolver:
    """Sparse direct solver front end. ``backend`` in 'auto'|'pardiso'|'umfpack'|'splu'."""

    def __init__(self, backend: str = "auto"):
        avail = available_backends()
        if backend == "auto":
            backend = avail[0]
        if backend not in ("pardiso", "umfpack", "splu"):
            raise ValueError(f"unknown linear backend {backend!r}")
        if backend not in avail:
            warnings.warn(f"linear backend {backend!r} unavailable, using {avail[0]!r}")
            backend = avail[0]
        self.backend = backend
        self._pardiso = _Pardiso() if backend == "pardiso" else None
        self.stats = {"factorizations": 0, "solves": 0, "time_factor": 0.0, "time_solve": 0.0}

    def factorize(self, A: sp.spmatrix) -> Factorization:
        t0 = time.perf_counter()
        n = A.shape[0]
        if self.backend == "pardiso":
            try:
                inertia = self._pardiso.factorize(A)
            except Exception as exc:  # PARDISO error codes -> typed error
                raise NumericalError(f"PARDISO factorisation failed: {exc}",
                                     backend="pardiso") from exc
            solve = self._pardiso.solve
        else:
            import scipy.sparse.linalg as _spla
            if self.backend == "umfpack":
                _spla.use_solver(useUmfpack=True)
            try:
                lu = spla.splu(sp.csc_matrix(A), permc_spec="COLAMD")
            except RuntimeError as exc:   # "Factor is exactly singular"
                raise NumericalError(f"sparse LU failed: {exc}", backend=self.backend) from exc
            inertia = None
            solve = lu.solve
        dt = time.perf_counter() - t0
        self.stats["factorizations"] += 1
        self.stats["time_factor"] += dt
        info = {}
        if self.backend == "pardiso":
            info["perturbed_pivots"] = self._pardiso.perturbed
        return Factorization(self.backend, n, _Timed(solve, self.stats), inertia, dt, info)

    def solve(self, A: sp.spmatrix, b: np.ndarray) -> np.ndarray:
        return self.factorize(A).solve(b)


class _Timed:
    def __init__(self, f, stats):
        self.f = f
        self.stats = stats

    def __call__(self, b):
        t0 = time.perf_counter()
        x = self.f(b)
        self.stats["solves"] += 1
        self.stats["time_solve"] += time.perf_counter() - t0
        return x


def shift_below_spectrum(solver: LinearSolver, K: sp.spmatrix, M: sp.spmatrix, *,
                         start: float, offset: int = 0, growth: float = 8.0,
                         max_tries: int = 40) -> tuple[float, Factorization]:
    """σ below the lowest eigenvalue of K v = λ M v, by Sylvester's law of inertia.

    σ = start·growth^k (start < 0), the first for which K − σM has no more than
    ``offset`` negative pivots (known zero modes); returns σ and that factorisation.
    Needs a backend with inertia (PARDISO). NumericalError after ``max_tries``.
    """
    sigma = start
    for _ in range(max_tries):
        fac = solver.factorize((K - sigma * M).tocsr())
        if fac.inertia[1] <= offset:
            return sigma, fac
        sigma *= growth
    raise NumericalError("could not bracket the lowest eigenvalue of the tangent",
                         sigma=sigma, tries=max_tries)


def stiffness_scale(K: sp.spmatrix, M: sp.spmatrix) -> float:
    """mean|K_ii| / mean|M_ii|: the eigenvalue scale of K v = λ M v (sets shifts, gaps)."""
    return float(np.mean(np.abs(K.diagonal()))) / max(float(np.mean(np.abs(M.diagonal()))),
                                                      1e-300)


def lowest_eigenpairs(K: sp.spmatrix, M: sp.spmatrix, k: int, *, offset: int = 0,
                      scale: float | None = None, vectors: bool = True):
    """The k lowest eigenpairs of K v = λ M v by shift-invert about σ just below the
    spectrum (:func:`shift_below_spectrum`, PARDISO; its factorisation is the operator),
    from a fixed ARPACK start vector (reproducible). Returns eigsh's output."""
    import scipy.sparse.linalg as spla

    Kc, Mc = sp.csr_matrix(K), sp.csr_matrix(M)
    scale = stiffness_scale(Kc, Mc) if scale is None else scale
    sigma, fac = shift_below_spectrum(LinearSolver("pardiso"), Kc, Mc, start=-1e-9 * scale,
                                      offset=offset)
    OPinv = spla.LinearOperator(Kc.shape, matvec=fac.solve, dtype=float)
    v0 = np.random.default_rng(12345).standard_normal(Kc.shape[0])
    return spla.eigsh(Kc, k=k, M=Mc, sigma=sigma, which="LM", OPinv=OPinv, v0=v0,
                      return_eigenvectors=vectors)


def default_solver() -> LinearSolver:
    return LinearSolver("auto")
