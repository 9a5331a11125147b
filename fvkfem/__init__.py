"""fvkfem: thin elastic sheets in the full Foppl-von Karman model with bending.

Layout (arrows point down only):
    cli        -> pipeline -> case, geometry, fem, numerics, analysis, io
    theory     imports no FEM; it is the reference everything else is checked against.
"""

__version__ = "0.1.0"
