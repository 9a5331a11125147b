"""Newton on one wrinkled-branch step, from a run's checkpoint (pipeline_drops.md).

    python3 validation/benchmarks/newton_wrinkled_step.py CASE.yaml RUN/checkpoints STEP \
        H[,H...] [energy|residual|none|accuracy|krylov|softchord|tangent ...]

Rebuilds the run's problem from its case (same mesh, from the mesh cache), reads the state
and the secant predictor's previous state of checkpoint STEP, and for each step length H
(decades of ε⁻¹) and line search runs Newton from the secant predictor at ε⁻¹ · 10^H,
printing the residual and step length of every iteration, and the times of one assembly,
one first and one repeated factorisation, one residual and one solve at the checkpoint.

Probes besides the line searches (session 8, pipeline_drops.md):
  accuracy   full Newton steps, printing the linear residual |K dx + R| / |R| of each
             direct solve (is the erratic convergence the linear algebra's?);
  krylov     Newton whose linear systems are solved by GMRES (rtol 1e-9) preconditioned by
             the checkpoint's factorisation (one factorisation for the whole step);
  softchord  chord steps with the checkpoint's factorisation on the complement of the six
             softest modes (eigsh, shift-invert at 0, mass metric), plus a small Newton in
             their span with the exact projected tangent;
  tangent    Newton (energy line search) from the tangent predictor x + h dx/ds instead
             of the secant one, dx/ds = -K^-1 dR/ds at the checkpoint
             (:func:`fvkfem.numerics.bendability.tangent_predictor`).
  modes      the six lowest eigenvalues of K v = lambda M v at the checkpoint over the
             stiffness scale mean|K_ii| / mean|M_ii|, then Newton (energy line search) with
             the M-fraction of every step |v_k^T M dx| / |dx|_M along each of them
             (session 12, pipeline_drops.md);
  exact      Newton with an exact line search: the zero of g(a) = R(x + a dx) . dx (the
             energy's slope along dx, from residuals: the energy itself cannot resolve
             these steps), bracketed from a = 1 by doubling, then regula falsi (Illinois)
             to |g| <= 1e-3 |g(0)|.
  descent    Newton (15 iterations, as the path) and, if it fails, the energy descent the
             path then runs twice: from the predictor (fvkfem.numerics.descent.descend, as
             before session 12) and from Newton's last iterate where its steps were the
             descent's own (descend_after_newton); their end states, iterations and times.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
import scipy.sparse.linalg as sla

from fvkfem.case.loader import load_case
from fvkfem.case.scene import Scene
from fvkfem.errors import ConvergenceError
from fvkfem.numerics.context import SolverContext
from fvkfem.numerics.bendability import tangent_predictor
from fvkfem.numerics.continuation import secant_predictor
from fvkfem.numerics.descent import descend, descend_after_newton
from fvkfem.numerics.eigen import stiffness_scale
from fvkfem.numerics.newton import newton
from fvkfem.workflow import mesh
from fvkfem.workflow.problem import make_problem
from fvkfem.workflow.reference import reference_predictions


def main(case_path: str, ckpt_dir: str, step: str, hs: str, *searches: str) -> None:
    scene = Scene.from_case(load_case(Path(case_path)))
    ctx = SolverContext(scene.discretization.linear_solver)
    ref = reference_predictions(scene, ctx)
    mp = mesh.plan(scene, ref, eps_inv=float(scene.continuation.get("stop")
                                             or scene.bendability))
    P = make_problem(scene, mesh.build(scene, ref, mp), ctx,
                     D=scene.D_at(float(scene.continuation["start"])))
    with np.load(Path(ckpt_dir) / f"step_{int(step):04d}.npz") as z:
        x, xp, meta = np.array(z["x"]), np.array(z["x_prev"]), json.loads(str(z["meta"]))
    st = meta["state"]
    s, sp = st["s"], st["s_prev"]
    print(f"{P.n} DOFs, checkpoint {step}: eps^-1 = {10**s:.4g}, the path's next step "
          f"{st['h']:.3g} decades")
    P.set_param("D", scene.D_at(10**s))
    solver = ctx.linear_solver()
    t = [time.perf_counter()]
    r, K = P.residual_and_tangent(x); t.append(time.perf_counter())
    solver.factorize(K); t.append(time.perf_counter())
    fac = solver.factorize(K); t.append(time.perf_counter())
    P.residual(x); t.append(time.perf_counter())
    fac.solve(r); t.append(time.perf_counter())
    d = np.diff(t)
    print(f"assembly {d[0]:.2f} s, factorisation {d[1]:.2f} s (first) {d[2]:.2f} s "
          f"(repeated), residual {d[3]:.3f} s, solve {d[4]:.3f} s")
    # the probes' factorisation of the checkpoint's tangent, on its own handle (Newton
    # below refactorises ``solver``, whose factors ``fac`` would then silently follow)
    fac = ctx.linear_solver().factorize(K) if set(searches) & set(PROBES) else None
    for h in (float(a) for a in hs.split(",")):
        for ls in searches or ("energy",):
            xg = secant_predictor(x, xp, h, s - sp)
            P.set_param("D", scene.D_at(10 ** (s + h)))
            t0 = time.perf_counter()
            if ls in PROBES:
                PROBES[ls](P, xg, solver, fac, (x, s), scene)
                print(f"h = {h}, {ls}: {time.perf_counter() - t0:.1f} s")
                continue
            try:
                res = newton(P, xg, ctx, max_iter=15, linear_solver=solver,
                             line_search=None if ls == "none" else ls)
                hist, ok = res.history, True
            except ConvergenceError as exc:
                hist, ok = exc.details.get("history") or [], False
            print(f"h = {h}, line search {ls}: {'converged' if ok else 'NOT converged'} "
                  f"in {len(hist) - 1} iterations, {time.perf_counter() - t0:.1f} s")
            for rec in hist:
                print(f"    {rec['iteration']:3d}  |R| = {rec['residual']:.2e}"
                      + (f"  alpha {rec['alpha']:.3g}  step {rec['step']:.2e}"
                         if "alpha" in rec else ""))


def _tol(r: np.ndarray) -> float:
    """The Newton tolerance of these probes: 1e-10 of max(|R(predictor)|, 1e-3)."""
    return 1e-10 * max(float(np.linalg.norm(r)), 1e-3)


def probe_accuracy(P, x, solver, fac, at, scene) -> None:
    """Full Newton steps with the linear residual of every direct solve."""
    r = P.residual(x)
    tol = _tol(r)
    for it in range(15):
        r, K = P.residual_and_tangent(x)
        nr = float(np.linalg.norm(r))
        if nr <= tol:
            break
        dx = -solver.factorize(K).solve(r)
        print(f"    {it:3d}  |R| = {nr:.2e}  |K dx + R|/|R| = "
              f"{np.linalg.norm(K @ dx + r) / nr:.1e}  |dx| = {np.linalg.norm(dx):.2e}")
        x = x + dx
    print(f"    final |R| = {np.linalg.norm(P.residual(x)):.2e} (tol {tol:.1e})")


def probe_krylov(P, x, solver, fac, at, scene) -> None:
    """Newton with GMRES preconditioned by the checkpoint's factorisation ``fac``."""
    pre = sla.LinearOperator((P.n, P.n), matvec=fac.solve, dtype=float)
    r, K = P.residual_and_tangent(x)
    tol, total = _tol(r), 0
    for it in range(30):
        nr = float(np.linalg.norm(r))
        if nr <= tol:
            break
        count = [0]
        dx, _ = sla.gmres(K, -r, M=pre, rtol=1e-9, atol=0.0, restart=60, maxiter=3,
                          callback=lambda _res: count.__setitem__(0, count[0] + 1),
                          callback_type="pr_norm")
        total += count[0]
        print(f"    {it:3d}  |R| = {nr:.2e}  GMRES {count[0]:3d}  |K dx + R|/|R| = "
              f"{np.linalg.norm(K @ dx + r) / nr:.1e}  |dx| = {np.linalg.norm(dx):.2e}")
        x = x + dx
        r, K = P.residual_and_tangent(x)
    print(f"    {'converged' if np.linalg.norm(r) <= tol else 'NOT converged'}: "
          f"{total} GMRES iterations (preconditioner solves), 0 new factorisations")


def _soft_modes(P, fac, at, scene, k: int):
    """(K at the checkpoint, M, its k lowest eigenvalues and vectors of K v = λ M v by
    shift-invert at 0 with the checkpoint's factorisation ``fac``); P's D is kept."""
    x_ck, s = at
    D_target = P.get_param("D")
    P.set_param("D", scene.D_at(10 ** s))
    _, K_ck = P.residual_and_tangent(x_ck)
    P.set_param("D", D_target)
    M = P.mass_matrix()
    op = sla.LinearOperator(K_ck.shape, matvec=fac.solve, dtype=float)
    vals, Phi = sla.eigsh(K_ck, k=k, M=M, sigma=0.0, OPinv=op, which="LM", tol=1e-6)
    return K_ck, M, vals, Phi


def probe_softchord(P, x, solver, fac, at, scene, n_soft: int = 6, its: int = 60) -> None:
    """Chord steps off the soft span, a projected Newton in it (see the docstring)."""
    _, M, vals, Phi = _soft_modes(P, fac, at, scene, n_soft)
    print(f"    softest eigenvalues at the checkpoint: {np.sort(vals)}")
    r = P.residual(x)
    tol = _tol(r)
    for it in range(its):
        dx = -fac.solve(r)
        dx -= Phi @ (Phi.T @ (M @ dx))
        x = x + dx
        r, K = P.residual_and_tangent(x)
        y = -np.linalg.solve(Phi.T @ (K @ Phi), Phi.T @ r)
        x = x + Phi @ y
        r = P.residual(x)
        nr = float(np.linalg.norm(r))
        if it < 5 or it % 10 == 9:
            print(f"    {it:3d}  |R| = {nr:.2e}  |dx| = {np.linalg.norm(dx):.2e}  "
                  f"|y| = {np.linalg.norm(y):.2e}")
        if nr <= tol or not np.isfinite(nr):
            break
    print(f"    {'converged' if nr <= tol else 'NOT converged'} after {it + 1} chord steps")


def probe_tangent(P, x_sec, solver, fac, at, scene) -> None:
    """Newton (energy line search) from the tangent predictor; the secant's |R| beside."""
    x_ck, s = at
    D_target = P.get_param("D")
    D_ck = scene.D_at(10 ** s)
    P.set_param("D", D_ck)
    dx_ds = tangent_predictor(P, x_ck, scene.D_at, s)   # the path's own first-step predictor
    x = x_ck + np.log10(D_ck / D_target) * dx_ds        # h = s_target - s (D ∝ 1/eps^-1)
    P.set_param("D", D_target)
    print(f"    predictor |R|: tangent {np.linalg.norm(P.residual(x)):.2e}, secant "
          f"{np.linalg.norm(P.residual(x_sec)):.2e}; |x_tangent - x_secant| = "
          f"{np.linalg.norm(x - x_sec):.2e}")
    try:
        res = newton(P, x, None, max_iter=15, linear_solver=solver, line_search="energy")
        hist, ok = res.history, True
    except ConvergenceError as exc:
        hist, ok = exc.details.get("history") or [], False
    print(f"    {'converged' if ok else 'NOT converged'} in {len(hist) - 1} iterations: |R| "
          + " ".join(f"{rec['residual']:.1e}" for rec in hist))


def probe_modes(P, x, solver, fac, at, scene, k: int = 6) -> None:
    """The lowest eigenvalues at the checkpoint, and Newton's steps measured along them."""
    K_ck, M, vals, Phi = _soft_modes(P, fac, at, scene, k)
    kscale = stiffness_scale(K_ck, M)
    order = np.argsort(vals)
    vals, Phi = vals[order], Phi[:, order]
    Phi = Phi / np.sqrt(np.einsum("ij,ij->j", Phi, M @ Phi))
    print("    lowest eigenvalues / stiffness scale at the checkpoint: "
          + " ".join(f"{v / kscale:.2e}" for v in vals))
    states = [np.array(x, copy=True)]
    tangent = P.tangent

    def recording(xx):
        states.append(np.array(xx, copy=True))
        return tangent(xx)

    P.tangent = recording           # Newton assembles the tangent at every accepted iterate
    try:
        res = newton(P, x, None, max_iter=30, linear_solver=solver, line_search="energy")
        states.append(res.x)
        hist, ok = res.history, True
    except ConvergenceError as exc:
        hist, ok = exc.details.get("history") or [], False
    finally:
        del P.tangent
    print(f"    {'converged' if ok else 'NOT converged'} in {len(hist) - 1} iterations")
    for i, rec in enumerate(hist[1:], start=1):
        line = (f"    {i:3d}  |R| = {rec['residual']:.2e}  alpha {rec.get('alpha', 0):.3g}")
        if i < len(states):
            dx = states[i] - states[i - 1]
            n = float(np.sqrt(dx @ (M @ dx)))
            line += "  along the modes: " + " ".join(
                f"{abs(c) / max(n, 1e-300):.2f}" for c in Phi.T @ (M @ dx))
        print(line)


def probe_exact(P, x, solver, fac, at, scene, max_iter: int = 30) -> None:
    """Newton with the exact line search on the slope g(a) = R(x + a dx) . dx."""
    r, K = P.residual_and_tangent(x)
    tol, n_res = _tol(r), 0
    for it in range(max_iter + 1):
        nr = float(np.linalg.norm(r))
        if nr <= tol or it == max_iter:
            break
        dx = -solver.factorize(K).solve(r)
        g0 = float(r @ dx)
        a = 1.0
        ga = float(P.residual(x + dx) @ dx)
        n_res += 1
        if abs(ga) > 1e-3 * abs(g0):
            lo, g_lo, hi, g_hi = 0.0, g0, a, ga
            while g_hi < 0 and hi < 8.0:          # the minimum lies beyond: bracket it
                lo, g_lo, hi = hi, g_hi, 2.0 * hi
                g_hi = float(P.residual(x + hi * dx) @ dx)
                n_res += 1
            for _ in range(4):
                a = lo - g_lo * (hi - lo) / (g_hi - g_lo)
                ga = float(P.residual(x + a * dx) @ dx)
                n_res += 1
                if abs(ga) <= 1e-3 * abs(g0):
                    break
                if ga < 0:
                    lo, g_lo, g_hi = a, ga, 0.5 * g_hi
                else:
                    hi, g_hi, g_lo = a, ga, 0.5 * g_lo
        print(f"    {it:3d}  |R| = {nr:.2e}  alpha {a:.3g}")
        x = x + a * dx
        r, K = P.residual_and_tangent(x)
    print(f"    {'converged' if nr <= tol else 'NOT converged'} in {it} iterations "
          f"(|R| = {nr:.2e}, tol {tol:.1e}), {n_res} residuals in the line searches")


def probe_descent(P, x, solver, fac, at, scene) -> None:
    """The path's Newton, then both descents after its failure (see the docstring)."""
    try:
        newton(P, x, None, max_iter=15, linear_solver=solver)
        print("    Newton converged: no descent")
        return
    except ConvergenceError as exc:
        failed = exc
    print(f"    Newton failed: {failed}")
    out = {}
    for name, run in (("descend", lambda: descend(P, x)),
                      ("descend_after_newton", lambda: descend_after_newton(P, x, failed))):
        t0 = time.perf_counter()
        res = run()
        out[name] = res
        print(f"    {name}: converged {res.converged}, {res.iterations} iterations, "
              f"|R| = {res.residual_norm:.2e}, E = {P.energy(res.x):.12e}, "
              f"{time.perf_counter() - t0:.1f} s")
    a, b = out["descend"].x, out["descend_after_newton"].x
    print(f"    |x_after - x_descend| / |x_descend| = "
          f"{np.linalg.norm(a - b) / np.linalg.norm(a):.2e}")


#: probes selectable in place of a line search
PROBES = {"accuracy": probe_accuracy, "krylov": probe_krylov, "softchord": probe_softchord,
          "tangent": probe_tangent, "modes": probe_modes, "exact": probe_exact,
          "descent": probe_descent}


if __name__ == "__main__":
    main(*sys.argv[1:])
