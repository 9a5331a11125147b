"""The band of stable wrinkle numbers of a drop at the end of a run.

A continuation path ends on whichever wrinkle number its mode changes left it on; at the
same bendability other numbers can be stable too (seen: one drop alone at (4 R, 0) ends at
N = 9, the same drop with a neighbour 8 R away at N = 10; ``validation/benchmarks/
drops_interaction.md``). :func:`run_band` reads a finished run folder (its case and last
checkpoint), makes the states of N + s wrinkles about one drop from the end state and
descends each to a stable equilibrium (:func:`fvkfem.analysis.pattern_shift.wrinkle_band`),
then measures each end state as the pipeline measures a final state
(:func:`fvkfem.workflow.analyse.analyse_state`). The band is the set of N of the stable
end states (a seed may slide to another N: seen 8 -> 12); the preferred N is the one of
least energy among them.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from fvkfem.analysis.measure import sampling_annulus
from fvkfem.analysis.pattern_shift import wrinkle_band
from fvkfem.case.loader import load_case
from fvkfem.case.parameters import PARAMETERS
from fvkfem.case.schema import Case
from fvkfem.case.scene import Scene
from fvkfem.errors import InputError
from fvkfem.numerics.context import SolverContext
from fvkfem.workflow import mesh
from fvkfem.workflow.analyse import analyse_state
from fvkfem.workflow.checkpoints import Checkpoints, mesh_fingerprint
from fvkfem.workflow.problem import make_problem
from fvkfem.workflow.reference import reference_predictions


def last_checkpoint(run: Path, case: Case) -> tuple[np.ndarray, float, Path, Checkpoints]:
    """(x, ε⁻¹, file, checkpoints) of the last intact checkpoint of the run folder ``run``
    of ``case``, read as ``--resume`` reads it (:meth:`Checkpoints.load`: checksums, the
    case it was made for); it must be a step of a bendability path."""
    ckpt = Checkpoints(Path(run), json.loads(case.model_dump_json()),
                       case.continuation.parameter if case.continuation else None)
    got = ckpt.load()
    if got is None:
        raise InputError(f"{run}/checkpoints: no checkpoint (a run of a bendability path "
                         "keeps them)", path="run", value=str(run),
                         allowed="a run folder of a bendability path")
    path = ckpt.dir / f"step_{got['index']:04d}.npz"
    state = got["state"] or {}
    if state.get("kind", "bendability") != "bendability" or "s" not in state:
        raise InputError(f"{path}: not a step of a bendability path", path="run",
                         value=str(run), allowed="a run folder of a bendability path")
    return got["x"], 10 ** float(state["s"]), path, ckpt


def end_number(row: dict[str, Any]) -> int | None:
    """A band row's end N: the analysed one (``drop.N``, as the run's summary measures
    it) where the row was analysed, else the descent's own label."""
    d = row.get("drop")
    n = d.get("N") if d else row.get("N")
    return None if n is None else int(n)


def band_of(rows: Sequence[dict[str, Any]]) -> tuple[list[int], int | None]:
    """(band, preferred) of :func:`~fvkfem.analysis.pattern_shift.wrinkle_band` rows: the
    sorted end N (:func:`end_number`) of every end state whose descent converged (a
    stable equilibrium, whatever N it was seeded with: a seed can slide to another stable
    N), and the N of least energy among them (None if the band is empty)."""
    inside = [r for r in rows if r.get("converged") and end_number(r) is not None
              and r.get("energy") is not None]
    band = sorted({end_number(r) for r in inside})
    return band, (end_number(min(inside, key=lambda r: r["energy"])) if inside else None)


def run_band(run: Path, shifts: Sequence[int], *, drop: int = 0,
             case: Path | None = None, log: Callable[[str], None] = print) -> dict[str, Any]:
    """The band at the end of the run folder ``run`` (case: ``run/case.yaml`` unless
    given; a bendability path, refused otherwise before anything is computed). Returns
    ``band`` (sorted N), ``preferred`` (N of least energy in the band), ``path_N`` (the
    run's own end state's, analysed), ``rows`` (per shift: seeded and end N, energy,
    converged, iterations, inertia, seconds and, for converged rows, ``drop``: T_I, N,
    L_I, L_O, amplitude of the analysed end state), ``dofs``, ``eps_inv``,
    ``checkpoint``."""
    t0 = time.perf_counter()
    run = Path(run)
    source = load_case(case or run / "case.yaml")
    scene = Scene.from_case(source)
    c = scene.continuation
    if not c or PARAMETERS[c["parameter"]].driver != "bendability":
        raise InputError("the band of stable wrinkle numbers is read at the end of a "
                         "bendability path", path="continuation.parameter",
                         value=(c or {}).get("parameter"), allowed="bendability")
    x, eps_ck, path, ckpt = last_checkpoint(run, source)
    ctx = SolverContext(scene.discretization.linear_solver)
    ref = reference_predictions(scene, ctx)
    eps_end = float(c.get("stop") or scene.bendability)
    bundle = mesh.build(scene, ref, mesh.plan(scene, ref, eps_inv=eps_end))
    P = make_problem(scene, bundle, ctx, D=scene.D_at(eps_end))
    ckpt.bind(bundle.key, mesh_fingerprint(bundle.mesh), int(P.n))   # the resume's check
    if not math.isclose(eps_ck, eps_end, rel_tol=1e-6):
        raise InputError(f"{path}: its eps^-1 = {eps_ck:.6g}, the case ends at "
                         f"{eps_end:.6g} (the run did not finish)", path="run",
                         value=str(run), allowed="the finished run of the case as written")
    center = scene.drop_center(drop)
    r_lo, r_hi = sampling_annulus(scene, *ref.zone(drop), index=drop)
    log(f"{P.n} DOFs, {path.name} at eps^-1 = {eps_ck:.6g}; drop {drop} at "
        f"{tuple(round(c, 3) for c in center)}, circles {r_lo:.3f} .. {r_hi:.3f} R "
        f"({time.perf_counter() - t0:.0f} s to set up)")
    rows = wrinkle_band(P, x, ctx, center, np.linspace(r_lo, r_hi, 60), shifts, log=log)
    L = scene.length_scale
    start = analyse_state(P, x, scene, ref, bundle).summary["drops"][drop]
    path_N = (start.get("wrinkles") or {}).get("number")
    for r in rows:
        xe = r.pop("x", None)
        if r.get("converged") and xe is not None:
            d = analyse_state(P, xe, scene, ref, bundle).summary["drops"][drop]
            w = d.get("wrinkles") or {}
            r["drop"] = {"T_I": d.get("T_I"), "N": w.get("number"), "L_I": w.get("L_I"),
                         "L_O": w.get("L_O"), "amplitude": w.get("amplitude")}
        if r.get("amplitude") is not None:
            r["amplitude_m"] = float(r["amplitude"]) * L
    band, preferred = band_of(rows)
    return {"run": str(run), "checkpoint": path.name, "eps_inv": eps_ck, "dofs": int(P.n),
            "drop": drop, "center": [float(c) for c in center], "circles": [r_lo, r_hi],
            "path_N": path_N, "band": band, "preferred": preferred, "rows": rows,
            "wall_s": time.perf_counter() - t0}
