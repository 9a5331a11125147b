"""The clamped-and-held FvK plate in NGSolve: HHJ moments + Lagrange w + P2 membrane.

Benchmark-only (the anchor of issue 4); ``ngsolve`` is imported only inside this module's
functions, so fvkfem works without it (``pip install ngsolve`` or ``fvkfem[bench]``).

Discretisation (NGSolve's HHJ tutorial convention, order k): moments sigma in
``HDivDiv(order=k)`` (normal-normal continuous), w in ``H1(order=k+1)``, in-plane u in
``VectorH1(order=2)``; disc meshed by Netgen from an OCC circle, curved elements of order
k+1. Same nondimensional problem as ``fvkfem.bench.scenes.PlateScene`` (Y = E t = 1, a = 1,
nu = 0.3, q a^4/(E t^4) = 100). Moments are scaled, M = D s. The discrete Lagrangian

    L(u, w, s) = int 1/2 N(eps):eps + D <s, hess w> - D/2 s:C^-1 s + q w  dA,
    eps = sym grad u + 1/2 grad w (x) grad w,  C^-1 s = (s - nu/(1+nu) tr(s) I)/(1-nu),
    <s, hess w> = sum_T int_T s:hess w - int_dT s_nn dw/dn

is made stationary. Its first variation is written as a nonlinear form (trial u, w, s;
test du, dw, ds; ``.Compile()``d); NGSolve linearises it for ``solvers.Newton``.
Clamped: w = 0 (Dirichlet), dw/dn = 0 natural (s_nn free on the boundary); held: u = 0.
Static condensation (``condense=True``) eliminates the element-interior DOFs; the solver
is PARDISO when NGSolve has it (else UMFPACK). (The same first variation written as
``Variation(energy)`` gives the same w(0) to all digits and linearises about 2x slower.)
"""

from __future__ import annotations

import time

from .scenes import NU, PlateScene


def available() -> tuple[bool, str]:
    try:
        import ngsolve
        return True, ngsolve.__version__
    except Exception as exc:
        return False, f"{type(exc).__name__}: {exc}"


def solve(h: float, order: int = 2, scene: PlateScene = PlateScene(), *,
          inverse: str = "pardiso", maxerr: float = 1e-10, maxit: int = 30,
          task_manager: bool = False) -> dict:
    """One NGSolve solve at mesh size ``h``; returns DOFs, w(0) and phase wall times.

    ``maxerr``: NGSolve's Newton stops when sqrt(|du . r|) < maxerr; here sqrt(energy) ~ 2e-3,
    so 1e-10 is ~5e-8 relative (1e-12 can sit on the roundoff floor on fine meshes).
    ``task_manager``: run Newton inside ``ngsolve.TaskManager()`` (NGSolve's threads; they
    busy-wait, which is slower on an oversubscribed machine) or not (single-threaded
    assembly; the sparse solver may still use its own threads)."""
    import contextlib
    t_all = time.perf_counter()
    import ngsolve as ng
    from netgen.occ import Circle, OCCGeometry
    from ngsolve.solvers import Newton

    t0 = time.perf_counter()
    face = Circle((0.0, 0.0), 1.0).Face()
    face.edges.name = "outer"
    mesh = ng.Mesh(OCCGeometry(face, dim=2).GenerateMesh(maxh=h))
    mesh.Curve(order + 1)
    t_mesh = time.perf_counter() - t0

    t0 = time.perf_counter()
    Y, D, q = 1.0, scene.D, scene.q
    fes = (ng.VectorH1(mesh, order=2, dirichlet="outer")
           * ng.H1(mesh, order=order + 1, dirichlet="outer")
           * ng.HDivDiv(mesh, order=order))
    (u, w, s), (du, dw, ds) = fes.TnT()
    n = ng.specialcf.normal(2)
    I2 = ng.Id(2)
    gw, gdw = ng.grad(w), ng.grad(dw)
    eps = ng.Sym(ng.grad(u)) + 0.5 * ng.OuterProduct(gw, gw)
    deps = ng.Sym(ng.grad(du)) + ng.Sym(ng.OuterProduct(gw, gdw))
    N = Y / (1 - NU ** 2) * ((1 - NU) * eps + NU * ng.Trace(eps) * I2)

    def cinv(m):
        return (m - NU / (1 + NU) * ng.Trace(m) * I2) / (1 - NU)

    hess = lambda f: f.Operator("hesse")   # noqa: E731
    nn = lambda m, g: ng.InnerProduct(m * n, n) * ng.InnerProduct(g, n)   # noqa: E731
    a = ng.BilinearForm(fes, symmetric=True, condense=True)
    a += (ng.InnerProduct(N, deps) + D * ng.InnerProduct(s, hess(dw))
          + D * ng.InnerProduct(ds, hess(w)) - D * ng.InnerProduct(cinv(s), ds)
          + q * dw).Compile() * ng.dx
    a += (-D * nn(s, gdw) - D * nn(ds, gw)) * ng.dx(element_boundary=True)
    gf = ng.GridFunction(fes)
    free_all = fes.FreeDofs()
    free_cond = fes.FreeDofs(True)
    t_setup = time.perf_counter() - t0

    t0 = time.perf_counter()
    with (ng.TaskManager() if task_manager else contextlib.nullcontext()):
        try:
            status, its = Newton(a, gf, freedofs=free_cond, maxit=maxit, maxerr=maxerr,
                                 inverse=inverse, printing=False)
        except Exception:
            if inverse == "umfpack":
                raise
            inverse = "umfpack"
            gf.vec[:] = 0.0
            status, its = Newton(a, gf, freedofs=free_cond, maxit=maxit, maxerr=maxerr,
                                 inverse=inverse, printing=False)
    t_newton = time.perf_counter() - t0
    w0 = float(gf.components[1](mesh(0.0, 0.0)))
    return {"h": h, "order": order, "elements": mesh.ne, "dofs_total": fes.ndof,
            "dofs_free": int(sum(free_all)), "dofs_condensed": int(sum(free_cond)),
            "w0": w0, "newton_iterations": int(its), "converged": status == 0,
            "inverse": inverse, "task_manager": task_manager,
            "time_s": {"mesh": t_mesh, "setup": t_setup, "newton": t_newton,
                       "total": time.perf_counter() - t_all},
            "version": ng.__version__,
            "discretisation": f"HDivDiv order {order} (moments), H1 order {order + 1} (w), "
                              f"VectorH1 order 2 (u), curved order {order + 1}, condensed"}


def solve_in_subprocess(h: float, order: int = 2, task_manager: bool = False,
                        inverse: str = "pardiso", timeout: float = 1800.0) -> dict:
    """``solve`` in a fresh Python process (times measured inside it). Measured on this
    machine: in a process where fvkfem's PARDISO (pypardiso, MKL) has already run, the same
    NGSolve solve took 130 s instead of 2.35 s (h = 0.2), so the anchor runs NGSolve here."""
    import json
    import os
    import subprocess
    import sys
    from pathlib import Path
    root = str(Path(__file__).resolve().parents[2])
    env = dict(os.environ, PYTHONPATH=root + (os.pathsep + os.environ["PYTHONPATH"]
                                              if os.environ.get("PYTHONPATH") else ""))
    code = ("import sys; from fvkfem.bench import ngsolve_plate as m, report; "
            f"print(report.dumps(m.solve({h!r}, {order!r}, task_manager={task_manager!r}, "
            f"inverse={inverse!r})))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       timeout=timeout)
    if p.returncode != 0:
        raise RuntimeError(p.stderr.strip().splitlines()[-1] if p.stderr else "failed")
    rec = json.loads([ln for ln in p.stdout.splitlines() if ln.startswith("{")][-1])
    rec["process"] = "fresh subprocess"
    return rec
