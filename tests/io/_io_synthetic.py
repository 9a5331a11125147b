"""Synthetic sheets for the io tests: a disc with a dip under a drop and radial wrinkles.

Lengths in units of the drop radius (R = 1, sheet radius 8) unless scaled by the caller.
"""

from __future__ import annotations

import numpy as np

R_SHEET = 8.0
R_DROP = 1.0
M_WRINKLE = 20
A_WRINKLE = 0.01


def disc_mesh(nrefs: int = 5, radius: float = R_SHEET, refine_below: float | None = None,
              extra: int = 0):
    """skfem ``MeshTri.init_circle(nrefs)`` scaled to ``radius``; optionally refine the
    elements with centroid radius < ``refine_below`` ``extra`` more times."""
    import skfem

    m = skfem.MeshTri.init_circle(nrefs).scaled(radius)
    for _ in range(extra):
        cen = m.p[:, m.t].mean(axis=1)
        m = m.refined(np.nonzero(np.hypot(*cen) < refine_below)[0])
    return m.p.T.copy(), m.t.T.copy()


def ring_mesh(radii=None, n_theta: int = 96):
    """Polar mesh: a centre node and ``n_theta`` equally spaced nodes on every ring."""
    radii = np.linspace(0.25, R_SHEET, 32) if radii is None else np.asarray(radii, float)
    th = 2 * np.pi * np.arange(n_theta) / n_theta
    pts = [np.zeros((1, 2))]
    for r in radii:
        pts.append(np.column_stack([r * np.cos(th), r * np.sin(th)]))
    pts = np.vstack(pts)
    tri = []
    j = np.arange(n_theta)
    jn = (j + 1) % n_theta
    tri.append(np.column_stack([np.zeros(n_theta, int), 1 + j, 1 + jn]))
    for k in range(len(radii) - 1):
        a, b = 1 + k * n_theta, 1 + (k + 1) * n_theta
        tri.append(np.column_stack([a + j, b + j, b + jn]))
        tri.append(np.column_stack([a + j, b + jn, a + jn]))
    return pts, np.vstack(tri)


def axisym_w(r):
    """Dip under the drop (w = -0.1(1 - r^2) - 0.05 inside r < 1), logarithmic rise outside,
    w = 0 at the edge; continuous, with a slope kink at the contact line."""
    r = np.asarray(r, float)
    outer = -0.05 * np.log(r.clip(1e-300) / R_SHEET) / np.log(R_DROP / R_SHEET)
    return np.where(r < R_DROP, -0.05 - 0.1 * (1 - r**2), outer)


def wrinkles(r, th, m: int = M_WRINKLE, amp: float = A_WRINKLE):
    """amp cos(m theta) in 1 < r < 2 with a smooth sin envelope."""
    r = np.asarray(r, float)
    env = np.where((r > 1) & (r < 2), np.sin(np.pi * (r - 1)), 0.0)
    return amp * env * np.cos(m * th)


def sheet_w(points, m: int = M_WRINKLE, amp: float = A_WRINKLE):
    r = np.hypot(points[:, 0], points[:, 1])
    th = np.arctan2(points[:, 1], points[:, 0])
    return axisym_w(r) + wrinkles(r, th, m, amp)
