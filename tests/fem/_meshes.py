"""Test-only polar meshes (concentric rings, 'zipper' triangulation between rings).

Every ring radius is a circle carried exactly by mesh edges, so contact lines (drops) and
inner edges (annuli) are represented as the FEM core expects. Not the production mesher
(that is fvkfem.geometry); these exist so that the FEM tests do not depend on gmsh.
"""

from __future__ import annotations

import numpy as np
from skfem import MeshTri


def _ring_radii(r0, r1, h):
    n = max(1, int(np.ceil((r1 - r0) / h - 1e-9)))
    return np.linspace(r0, r1, n + 1)


def polar_mesh(breaks, h, with_center=True, min_points=6):
    """Mesh of r in [breaks[0], breaks[-1]] with rings at every break.

    ``h``: target size, a float or a sequence (one size per interval between breaks).
    ``with_center``: breaks[0] must be 0; the centre is a vertex with a fan of triangles.
    """
    breaks = list(breaks)
    hs = list(h) if np.ndim(h) else [float(h)] * (len(breaks) - 1)
    radii = [breaks[0]]
    ring_h = [hs[0]]
    for k in range(len(breaks) - 1):
        rr = _ring_radii(breaks[k], breaks[k + 1], hs[k])[1:]
        radii.extend(rr)
        ring_h.extend([hs[k]] * len(rr))
    pts = []
    rings = []
    start = 0
    for i, r in enumerate(radii):
        if r == 0.0:
            pts.append(np.zeros((1, 2)))
            rings.append(np.array([0]))
            start = 1
            continue
        n = max(min_points, int(np.ceil(2 * np.pi * r / ring_h[i])))
        off = 0.5 * (i % 2) * 2 * np.pi / n
        a = off + 2 * np.pi * np.arange(n) / n
        pts.append(np.c_[r * np.cos(a), r * np.sin(a)])
        rings.append(np.arange(start, start + n))
        start += n
    p = np.vstack(pts)
    ang = np.mod(np.arctan2(p[:, 1], p[:, 0]), 2 * np.pi)
    tris = []
    for k in range(len(rings) - 1):
        L, U = rings[k], rings[k + 1]
        if L.size == 1:
            for j in range(U.size):
                tris.append((L[0], U[j], U[(j + 1) % U.size]))
            continue
        aL, aU = ang[L], ang[U]
        oL, oU = np.argsort(aL), np.argsort(aU)
        L, U, aL, aU = L[oL], U[oU], aL[oL], aU[oU]
        nL, nU = L.size, U.size
        aLx = np.r_[aL, aL[0] + 2 * np.pi, aL[1] + 2 * np.pi]
        aUx = np.r_[aU, aU[0] + 2 * np.pi, aU[1] + 2 * np.pi]
        # start both rings at their smallest angle; shift so the first pair is close
        i = j = 0
        while i < nL or j < nU:
            adv_L = j >= nU or (i < nL and aLx[i + 1] <= aUx[j + 1])
            if adv_L:
                tris.append((L[i % nL], L[(i + 1) % nL], U[j % nU]))
                i += 1
            else:
                tris.append((L[i % nL], U[(j + 1) % nU], U[j % nU]))
                j += 1
    t = np.array(tris).T
    # counter-clockwise orientation
    a, b, c = p[t[0]], p[t[1]], p[t[2]]
    s = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    t[[1, 2]] = np.where(s < 0, t[[2, 1]], t[[1, 2]])
    return MeshTri(p.T.copy(), t.copy())


def disc_with_circle(R=1.0, R_out=3.0, h_in=0.2, h_out=None):
    return polar_mesh([0.0, R, R_out], [h_in, h_out or h_in])


def annulus(R_in=1.0, R_out=3.0, h=0.2):
    return polar_mesh([R_in, R_out], h, with_center=False)


def _march(r0, r1, hfun):
    """Ring radii from r0 to r1 with spacing ~hfun(r), rescaled to end exactly at r1."""
    rs = [r0]
    while abs(rs[-1] - r0) < abs(r1 - r0):
        step = hfun(rs[-1])
        rs.append(rs[-1] + np.sign(r1 - r0) * step)
    rs = np.array(rs)
    rs = r0 + (rs - r0) * (r1 - r0) / (rs[-1] - r0)
    return rs


def graded_disc(R=1.0, R_out=3.0, h_min=0.02, h_max=0.2, grading=0.3, min_points=6):
    """Disc of radius R_out with an embedded circle r = R, size h_min there growing
    linearly (slope ``grading``) to h_max; rings are circles, so r = R is carried exactly."""
    hfun = lambda r: min(h_max, h_min + grading * abs(r - R))
    inner = _march(R, 0.0, hfun)[::-1]           # 0 ... R
    outer = _march(R, R_out, hfun)               # R ... R_out
    radii = np.r_[inner, outer[1:]]
    radii[0] = 0.0
    pts = [np.zeros((1, 2))]
    rings = [np.array([0])]
    start = 1
    for i, r in enumerate(radii[1:], start=1):
        n = max(min_points, int(np.ceil(2 * np.pi * r / hfun(r))))
        off = 0.5 * (i % 2) * 2 * np.pi / n
        a = off + 2 * np.pi * np.arange(n) / n
        pts.append(np.c_[r * np.cos(a), r * np.sin(a)])
        rings.append(np.arange(start, start + n))
        start += n
    return _zip_rings(np.vstack(pts), rings)


def _zip_rings(p, rings):
    ang = np.mod(np.arctan2(p[:, 1], p[:, 0]), 2 * np.pi)
    tris = []
    for k in range(len(rings) - 1):
        L, U = rings[k], rings[k + 1]
        if L.size == 1:
            for j in range(U.size):
                tris.append((L[0], U[j], U[(j + 1) % U.size]))
            continue
        aL, aU = ang[L], ang[U]
        oL, oU = np.argsort(aL), np.argsort(aU)
        L, U, aL, aU = L[oL], U[oU], aL[oL], aU[oU]
        nL, nU = L.size, U.size
        aLx = np.r_[aL, aL[0] + 2 * np.pi, aL[1] + 2 * np.pi]
        aUx = np.r_[aU, aU[0] + 2 * np.pi, aU[1] + 2 * np.pi]
        i = j = 0
        while i < nL or j < nU:
            if j >= nU or (i < nL and aLx[i + 1] <= aUx[j + 1]):
                tris.append((L[i % nL], L[(i + 1) % nL], U[j % nU]))
                i += 1
            else:
                tris.append((L[i % nL], U[(j + 1) % nU], U[j % nU]))
                j += 1
    t = np.array(tris).T
    a, b, c = p[t[0]], p[t[1]], p[t[2]]
    s = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    t[[1, 2]] = np.where(s < 0, t[[2, 1]], t[[1, 2]])
    return MeshTri(p.T.copy(), t.copy())
