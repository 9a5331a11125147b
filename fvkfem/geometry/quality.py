"""Triangle quality measures (angles, gmsh-style gamma, edge lengths)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Quality:
    """min/max angle [deg], min/mean gamma (2 r_in / r_circ, 1 = equilateral), edges."""

    min_angle_deg: float
    max_angle_deg: float
    min_gamma: float
    mean_gamma: float
    h_min: float
    h_max: float


def triangle_angles(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(3, nt) interior angles in degrees."""
    p = [points[:, triangles[k]] for k in range(3)]
    out = []
    for k in range(3):
        a = p[(k + 1) % 3] - p[k]
        b = p[(k + 2) % 3] - p[k]
        cosang = np.sum(a * b, axis=0) / (np.hypot(*a) * np.hypot(*b))
        out.append(np.degrees(np.arccos(np.clip(cosang, -1.0, 1.0))))
    return np.array(out)


def triangle_gamma(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """2 r_inscribed / r_circumscribed per triangle (gmsh's gamma; 1 for equilateral)."""
    p = [points[:, triangles[k]] for k in range(3)]
    la, lb, lc = (np.hypot(*(p[(k + 1) % 3] - p[k])) for k in range(3))
    d1, d2 = p[1] - p[0], p[2] - p[0]
    area = 0.5 * np.abs(d1[0] * d2[1] - d1[1] * d2[0])
    s = 0.5 * (la + lb + lc)
    r_in = area / s
    r_circ = la * lb * lc / (4.0 * area)
    return 2.0 * r_in / r_circ


def edge_lengths(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Lengths of the (2, k) vertex-pair edges."""
    return np.hypot(*(points[:, edges[1]] - points[:, edges[0]]))


def mesh_quality(points: np.ndarray, triangles: np.ndarray) -> Quality:
    ang = triangle_angles(points, triangles)
    gam = triangle_gamma(points, triangles)
    e = np.concatenate([np.hypot(*(points[:, triangles[(k + 1) % 3]] - points[:, triangles[k]]))
                        for k in range(3)])
    return Quality(float(ang.min()), float(ang.max()), float(gam.min()), float(gam.mean()),
                   float(e.min()), float(e.max()))
