"""Newton on one wrinkled-branch step, from a run's checkpoint (pipeline_drops.md).

    python3 validation/benchmarks/newton_wrinkled_step.py CASE.yaml RUN/checkpoints STEP \
        H[,H...] [energy|residual|none ...]

Rebuilds the run's problem from its case (same mesh, from the mesh cache), reads the state
and the secant predictor's previous state of checkpoint STEP, and for each step length H
(decades of ε⁻¹) and line search runs Newton from the secant predictor at ε⁻¹ · 10^H,
printing the residual and step length of every iteration, and the times of one assembly,
one first and one repeated factorisation, one residual and one solve at the checkpoint.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from fvkfem.case.loader import load_case
from fvkfem.case.scene import Scene
from fvkfem.errors import ConvergenceError
from fvkfem.numerics.context import SolverContext
from fvkfem.numerics.continuation import secant_predictor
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
    for h in (float(a) for a in hs.split(",")):
        for ls in searches or ("energy",):
            xg = secant_predictor(x, xp, h, s - sp)
            P.set_param("D", scene.D_at(10 ** (s + h)))
            t0 = time.perf_counter()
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


if __name__ == "__main__":
    main(*sys.argv[1:])
