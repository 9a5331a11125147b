"""Finish an interrupted bendability run from its checkpoints without the end-of-path
energy gain (a benchmark helper, not a feature):

    python3 validation/benchmarks/finish_without_energy_gain.py CASE.yaml RUN_DIR "REASON"

``fvkfem run CASE --out RUN_DIR --resume`` with ``fvkfem.workflow.solve.energy_gain``
replaced by its "not computed" event, whose reason (and the summary's diagnostic) is
REASON. Used where the gain's march along the unwrinkled branch stalled and the run's
other results (N, T_I, extents) were wanted (drops_interaction.md, FvK section); without
checkpoints in RUN_DIR the run starts from the beginning, still without the gain.
"""
import sys
from pathlib import Path
from fvkfem import pipeline
from fvkfem.errors import ConvergenceError
from fvkfem.workflow import solve

REASON = sys.argv[3]

def skip(P, x, scene, ref, ctx, rec, eps_end, **k):
    return solve._no_energy_gain(P, scene, rec, eps_end, float(P.energy(x)),
                                 ConvergenceError(REASON))

solve.energy_gain = skip
pipeline.run(Path(sys.argv[1]), Path(sys.argv[2]), verbose=False, resume=True)
