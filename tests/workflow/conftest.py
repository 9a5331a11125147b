"""Shared fixtures of the workflow tests: small physical scenes as validated cases, the
quickstart on a coarse mesh run as a user runs it, and a sector-mesh replicator (a full
annulus with exact m-fold symmetry)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from fvkfem.case.loader import parse_case
from fvkfem.case.schema import Case
from fvkfem.pipeline import run


def _material(Y: float, B: float, nu: float) -> tuple[float, float]:
    """(t, E) with E t = Y and E t³ / (12 (1 − ν²)) = B."""
    t = math.sqrt(12.0 * (1.0 - nu**2) * B / Y)
    return t, Y / t


@pytest.fixture(scope="session")
def lame_case():
    """``make(tau, eps_inv, ...)``: the Lamé annulus (no drop), both edges load-controlled.

    R_in = 1 mm, R_out = ``ratio`` R_in, T_out = 10 mN/m, T_in = τ T_out, Y = T_out /
    ``strain``, ε⁻¹ = T_in R_in² / B. Scene scales: L = R_in, S = T_out.
    """
    def make(tau: float, eps_inv: float, *, ratio: float = 3.0, strain: float = 1e-3,
             element: str = "morley", nu: float = 0.3) -> Case:
        R_in, T_out = 1.0e-3, 1.0e-2
        T_in = tau * T_out
        t, E = _material(T_out / strain, T_in * R_in**2 / eps_inv, nu)
        return parse_case({
            "name": "lame_test",
            "sheet": {"radius": ratio * R_in, "inner_radius": R_in, "thickness": t,
                      "young_modulus": E, "poisson_ratio": nu},
            "drops": [],
            "boundary": {"outer": {"type": "load", "tension": T_out},
                         "inner": {"type": "load", "tension": T_in}, "slope": "free"},
            "discretization": {"element": element, "refinement": 1.0, "sector": "none"},
            "model": {"stability": True}})
    return make


@pytest.fixture(scope="session")
def drop_case():
    """``make(T_pre, eps_inv, ...)``: one centred drop (R = 1 mm, γ = 72 mN/m, θ = 90°) on a
    clamped, pre-tensioned disc R_out = ``ratio`` R; Y = γ / ``gamma_tilde``,
    ε⁻¹ = γ R² / B. Scene scales: L = R, S = T* = (γ² Y)^{1/3}."""
    def make(T_pre: float, eps_inv: float, *, ratio: float = 3.0, gamma_tilde: float = 1e-3,
             element: str = "morley", nu: float = 0.3) -> Case:
        R, gamma = 1.0e-3, 0.072
        t, E = _material(gamma / gamma_tilde, gamma * R**2 / eps_inv, nu)
        return parse_case({
            "name": "drop_test",
            "sheet": {"radius": ratio * R, "thickness": t, "young_modulus": E,
                      "poisson_ratio": nu},
            "drops": [{"radius": R, "center": [0.0, 0.0], "surface_tension": gamma,
                       "contact_angle": 90.0}],
            "boundary": {"outer": {"type": "clamped", "pretension": T_pre}, "slope": "free"},
            "discretization": {"element": element, "refinement": 1.0, "sector": "none"},
            "model": {"stability": True}})
    return make


@pytest.fixture(scope="session")
def coarse_quickstart():
    """``make(folder, name, start)``: ``cases/quickstart.yaml`` run as a user runs it, on a
    coarse mesh (refinement 0.4, ``allow_coarse``) with its bendability path started at
    ``start`` and no fields or pictures; returns the summary."""
    case_file = Path(__file__).resolve().parents[2] / "cases" / "quickstart.yaml"

    def make(folder: Path, name: str, start: float) -> dict:
        case = yaml.safe_load(case_file.read_text())
        case["discretization"]["refinement"] = 0.4
        case["continuation"]["start"] = start
        case["output"] = {"fields": False, "pictures": False}
        path = folder / f"{name}.yaml"
        path.write_text(yaml.safe_dump(case))
        return run(path, folder / name, verbose=False, allow_coarse=True)
    return make


@pytest.fixture(scope="session")
def quickstart_from500(tmp_path_factory, coarse_quickstart) -> tuple[dict, Path]:
    """The coarse quickstart continued from eps^-1 = 500 (below its onset near 730 on this
    mesh, so the path has unwrinkled steps past its start): (summary, run folder; the case
    file is FOLDER.yaml beside it). One path for test_onset_slide (it slides onto the
    wrinkles) and test_energy_gain (its end-of-path gain, resumed in copies); read only."""
    tmp = tmp_path_factory.mktemp("quickstart_from500")
    return coarse_quickstart(tmp, "from500", 500.0), tmp / "from500"


def _facet_index(mesh) -> dict[tuple[int, int], int]:
    f = np.sort(mesh.facets, axis=0)
    return {(int(a), int(b)): k for k, (a, b) in enumerate(f.T)}


def replicate(bundle, copies: int):
    """``copies`` rotated copies of a gmsh sector mesh glued along the periodic sides.

    Returns (MeshTri, Periodic or None): with copies · angle = 2π the full annulus (or
    disc) whose mesh is exactly invariant under the rotation by the sector angle; with
    fewer copies a larger sector (angle · copies) with its own periodic pairing. The
    facets on the outer (inner) arc are named ``outer`` (``inner``), as gmsh bundles do.
    """
    from skfem import MeshTri

    from fvkfem.geometry import Periodic

    per = bundle.periodic
    p, t = bundle.mesh.p, bundle.mesh.t
    nv, a = p.shape[1], per.angle
    full = abs(copies * a - 2 * math.pi) < 1e-9
    if copies * a > 2 * math.pi + 1e-9:
        raise ValueError("more copies than fit in a full turn")
    rot = [np.array([[math.cos(k * a), -math.sin(k * a)], [math.sin(k * a), math.cos(k * a)]])
           for k in range(copies)]
    P = np.hstack([R @ p for R in rot])
    idx = np.arange(copies * nv).reshape(copies, nv)
    L, Rr = np.asarray(per.left), np.asarray(per.right)
    for k in range(copies - 1 + int(full)):   # copy k's left side is copy k+1's right side
        idx[(k + 1) % copies, Rr] = idx[k, L]
    used, inv = np.unique(idx.ravel(), return_inverse=True)
    inv = inv.reshape(copies, nv)
    mesh = MeshTri(P[:, used], np.hstack([inv[k][t] for k in range(copies)]))
    # name the arcs (an unnamed boundary would be split by radius, sides included)
    r = np.hypot(*mesh.p)
    bf = mesh.boundary_facets()
    ends = r[mesh.facets[:, bf]]
    on = lambda R: np.all(np.abs(ends - R) <= 1e-9 * r.max(), axis=0)  # noqa: E731
    mesh._boundaries = {"outer": bf[on(r.max())], "inner": bf[on(r.min())]} if r.min() > 0 \
        else {"outer": bf[on(r.max())]}
    if full:
        return mesh, None
    look = _facet_index(mesh)
    fa = np.sort(bundle.mesh.facets, axis=0)

    def facets(ids: np.ndarray, copy: int) -> np.ndarray:
        return np.array([look[tuple(sorted((int(inv[copy, fa[0, f]]), int(inv[copy, fa[1, f]]))))]
                         for f in ids], dtype=np.int32)

    return mesh, Periodic(inv[copies - 1, L], inv[0, Rr], copies * a,
                          facets(np.asarray(per.facets_left), copies - 1),
                          facets(np.asarray(per.facets_right), 0))


@pytest.fixture(scope="session")
def replicate_sector():
    return replicate
