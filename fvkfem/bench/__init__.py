"""Benchmarks of fvkfem: measurements that write reports (not timed tests).

One concept per module:

* ``scenes``        the benchmark problems (drop scene, clamped-and-held plate), their 1D
                    references and the measured quantities (w(0), T_I, T_O);
* ``scaling``       cost per Newton step vs DOFs on the drop scene, one fresh subprocess
                    per size (phase times, peak RSS, eigsh, growth exponent);
* ``elements``      error vs DOFs and vs wall time per deflection element (drop + plate);
* ``ngsolve_plate`` the clamped-and-held FvK plate in NGSolve (HHJ + P2 membrane), an
                    optional benchmark-only dependency imported only there;
* ``anchor``        NGSolve vs fvkfem on that plate, side by side in one process;
* ``report``        JSON / markdown / PNG writers shared by the above.

Command line: ``fvkfem bench`` (scaling), ``fvkfem bench --elements`` (elements + anchor).
"""
