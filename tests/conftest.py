"""The default suite runs its linear algebra on one thread.

At the suite's problem sizes (1e3 to 1e5 DOFs) a second PARDISO / OpenBLAS thread does
not shorten the wall time, while its spinning doubles the CPU time the suite is budgeted
by. Measured on the 2-core machine, quiet, 2026-12-18: ``tests/workflow/test_seed.py``
took 38.0 s wall and 61.3 CPU-s with the default threads, 37.4 s and 36.4 CPU-s with one.
Set here before any test module loads numpy or MKL; a value already in the environment
is kept (``MKL_NUM_THREADS=2 python3 -m pytest ...`` runs with two).
"""

import os

for _var in ("MKL_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
