"""A wrinkled start from the 2D tension field (``model.initial_state: tension_field``).

A bendability path reaches a wrinkled state at ε⁻¹ by following every step from below the
onset; on a full sheet without symmetry that costs 80+ Newton steps, each several
factorisations (``validation/benchmarks/pipeline_drops.md``). This module builds instead
one state at the case's own ε⁻¹ from the scene's 2D tension-field (TFT) solution, and the
solve phase relaxes it by energy descent to a stable equilibrium:

* in-plane displacement u and mean deflection ζ: the TFT state's, L²-projected onto the
  FvK spaces;
* in drop k's part of the sheet (the points nearer its centre than any other drop's), the
  wrinkles δw = A cos(N_k θ_k), θ_k the angle about the drop's centre (radial crests, the
  tension rays of an isolated drop);
* the amplitude takes up the TFT's slack strain: the wrinkles add ⟨½ (r⁻¹ ∂_θ δw)²⟩ =
  A² N² / (4 r²) to the hoop strain, and TFT's wrinkled strain falls short of the
  stress-free hoop strain by Δ = −(e2 + ν e1) (e1 > 0 > e2 + ν e1), so
  A = 2 r √Δ / N (zero where the TFT sheet is taut);
* N_k = round(SEED_FACTOR · N_CM,k), N_CM the Cerda–Mahadevan count of the drop's TFT zone
  (:func:`fvkfem.workflow.tft_mesh.cm_number`); SEED_FACTOR = 1.1 is the mean of N*/N_CM
  over the sector scans (the same calibration as the mesh's N_design): the seed aims at
  the energetically preferred wrinkle number.

One state, not a path: a drop's wrinkles have a band of stable wrinkle numbers at one ε⁻¹
(``validation/benchmarks/drops_interaction.md``). The descent ends at the stable state in
whose basin the seed lies; no history selects it. Measured: on the two-drop sheet at
ε⁻¹ = 300 the seed N = 14, 14 ended at 11, 12, the state the path reaches (energies equal
to 1e-9); at 995 seeds of 18 and 20 ended at the same state, N = 18, 19
(``validation/benchmarks/pipeline_drops.md``). The summary says where the state came
from (``initial_state``, event ``tension-field start``).

Each point of the sheet is wrinkled about its nearest drop centre: for equal drops the
pattern switches on their bisector, where the descent then reshapes it. A drop with no
tension-field zone (or too few directions to fit one) gets no wrinkles.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from fvkfem.analysis.sampling import P2Sampler
from fvkfem.analysis.tension_field_2d import TensionField2D, wrinkle_indicator
from fvkfem.case.scene import Scene
from fvkfem.errors import NumericalError
from fvkfem.fem import FvKProblem

from .tft_mesh import SAFETY, drop_design

#: seed wrinkle number / N_CM (module docstring)
SEED_FACTOR = SAFETY
#: a point of the FvK mesh may lie outside the TFT mesh where both approximate the same
#: curved boundary by different chords: evaluated in the nearest element when its
#: smallest barycentric coordinate is at least -OUTSIDE. The chord mismatch is about
#: h / (8 R_out) of an edge element (~0.01 on the TFT meshes); 0.05 leaves a margin and
#: still refuses a real geometry mismatch
OUTSIDE = 0.05


def wrinkle_amplitude(r: np.ndarray, slack: np.ndarray, N: int) -> np.ndarray:
    """A = 2 r √Δ / N: the amplitude whose hoop strain ⟨½ (r⁻¹ ∂_θ w)²⟩ = A² N²/(4 r²)
    equals the slack strain Δ ≥ 0 (Δ < 0: taut, no wrinkles)."""
    return 2.0 * np.asarray(r) * np.sqrt(np.maximum(slack, 0.0)) / float(N)


def wrinkle_seed(X: np.ndarray, centers: Sequence[Sequence[float]],
                 numbers: Sequence[int | None], slack: np.ndarray) -> np.ndarray:
    """δw at points X (2, ...): A cos(N_k θ_k) about the nearest drop centre k
    (:func:`wrinkle_amplitude`; a drop with N_k None gets none)."""
    X = np.asarray(X, float)
    c = np.asarray(centers, float).reshape(-1, 2)
    dist = np.stack([np.hypot(X[0] - ck[0], X[1] - ck[1]) for ck in c])
    nearest = np.argmin(dist, axis=0)
    out = np.zeros(X.shape[1:])
    for k, N in enumerate(numbers):
        if not N:
            continue
        sel = nearest == k
        th = np.arctan2(X[1][sel] - c[k, 1], X[0][sel] - c[k, 0])
        out[sel] = wrinkle_amplitude(dist[k][sel], slack[sel], int(N)) * np.cos(N * th)
    return out


@dataclass
class Seed:
    """The start state and what it was made from."""

    x: np.ndarray
    numbers: list[int | None]
    N_cm: list[float | None]
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {"method": "fvkfem.workflow.seed: the 2D tension-field state (u, zeta) "
                          "projected, plus wrinkles A cos(N theta) about each drop's centre "
                          "with A = 2 r sqrt(slack strain) / N, relaxed by energy descent",
                "seeded_numbers": list(self.numbers), "N_cm": list(self.N_cm),
                "seed_factor": SEED_FACTOR, "notes": list(self.notes)}


def seed_numbers(scene: Scene, tft: dict[str, Any]) -> tuple[list[int | None],
                                                              list[float | None]]:
    """(N_k, N_CM,k) per drop from the TFT zones (``TensionField2D.to_dict()``, SI) at the
    scene's bendability: N_k = max(2, round(SEED_FACTOR N_CM,k)); None where the tension
    field gives that drop no zone (:func:`fvkfem.workflow.tft_mesh.drop_design`)."""
    numbers: list[int | None] = []
    ncm: list[float | None] = []
    drops = tft.get("drops") or []
    for k in range(scene.n_drops):
        d = drop_design(scene, k, drops[k], scene.D_nd) if k < len(drops) else None
        ncm.append(None if d is None else float(d.N_cm))
        numbers.append(None if d is None else max(2, int(round(SEED_FACTOR * d.N_cm))))
    return numbers, ncm


def tension_field_seed(problem: FvKProblem, scene: Scene, tf: TensionField2D,
                       numbers: Sequence[int | None] | None = None) -> Seed:
    """The seed state of ``problem`` (an FvKProblem of ``scene``) from the TFT solution
    ``tf`` (with its fields); ``numbers`` overrides the wrinkle number per drop (default
    :func:`seed_numbers`; None everywhere: the tension field alone)."""
    if tf is None or tf.problem is None or tf.x is None:
        raise NumericalError("the tension-field seed needs the 2D tension-field solution "
                             "with its fields (solve_tension_field_2d(keep_fields=True))")
    n_auto, ncm = seed_numbers(scene, tf.to_dict())
    numbers = list(n_auto if numbers is None else numbers)
    Q, xq = tf.problem, tf.x
    u_full, z_full = Q.split(xq)
    q = tf.quadrature if tf.quadrature is not None else Q.quadrature_fields(xq)
    # Δ = -(e2 + nu e1) where wrinkled; in a slack zone (e1 <= 0) the indicator keeps
    # min(chi, e1), so Δ >= -e1 there
    slack = -wrinkle_indicator(Q, q)
    (ux, _), (uy, _) = Q.basis_u.split(u_full)
    # one sampler: the components' scalar P2 bases and zeta's have the same DOF layout
    samp = P2Sampler(Q.basis_w, k=48, outside=OUTSIDE)
    centers = [tuple(d.center) for d in scene.drops_nd]

    def at(values: np.ndarray, X: np.ndarray) -> np.ndarray:
        return samp(values, X.reshape(2, -1)).reshape(X.shape[1:])

    def fu(X: np.ndarray) -> np.ndarray:
        return np.array([at(ux, X), at(uy, X)])

    def fw(X: np.ndarray) -> np.ndarray:
        return at(z_full, X) + wrinkle_seed(X, centers, numbers, at(slack, X))

    y = np.zeros(problem.Ntot)
    y[: problem.Nu] = problem.basis_u.project(fu)
    y[problem.Nu:problem.Nu + problem.Nw] = problem.basis_w.project(fw)
    notes = [f"drop {k + 1}: the tension field gives it no wrinkled zone; no wrinkles "
             "seeded about it" for k, N in enumerate(numbers) if not N]
    return Seed(problem.restrict(problem.apply_bc(y)), numbers, ncm, notes)


__all__ = ["OUTSIDE", "SEED_FACTOR", "Seed", "seed_numbers", "tension_field_seed",
           "wrinkle_amplitude", "wrinkle_seed"]
