"""The tension-field seed (``model.initial_state: tension_field``, fvkfem.workflow.seed).

* the wrinkle ansatz: its amplitude takes up exactly the slack strain it is given (the
  hoop strain <1/2 (r^-1 d_theta w)^2> of A cos(N theta) is A^2 N^2 / (4 r^2), a closed
  form), nothing where the sheet is taut, each point wrinkled about its nearest drop;
* the sampler that carries the tension field to the FvK mesh evaluates points just
  outside its mesh (another chord of the same circle) in the nearest element;
* the seed on the FvK mesh of ``cases/two_drops_seeded.yaml`` (coarse): without wrinkles
  it is the tension field itself (u and zeta at sample points, against the tension
  field's own fields); its wrinkles have, about each drop, the wrinkle number asked for
  and the amplitude 2 r sqrt(slack)/N of the ansatz;
* the shipped case on a coarse mesh (~30 s): the seed's wrinkle numbers follow the
  module's rule (round(1.1 N_CM) per drop, from this run's tension field), the descent
  ends at a stable state (Sylvester inertia), every drop is wrinkled, and the summary
  says where the state came from; interrupted during the descent and resumed
  (``--resume``), it ends at the same state.
"""

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from skfem import Basis, ElementTriP2, MeshTri

from fvkfem import pipeline
from fvkfem.analysis.sampling import P2Sampler, state_sampler
from fvkfem.analysis.tension_field_2d import wrinkle_indicator
from fvkfem.case.loader import load_case
from fvkfem.case.scene import Scene
from fvkfem.cli import main
from fvkfem.errors import Interrupted
from fvkfem.numerics.context import Observer, SolverContext
from fvkfem.workflow import mesh, solve
from fvkfem.workflow.problem import make_problem
from fvkfem.workflow.reference import reference_predictions
from fvkfem.workflow.seed import (SEED_FACTOR, tension_field_seed, wrinkle_amplitude,
                                  wrinkle_seed)

CASE = Path(__file__).resolve().parents[2] / "cases" / "two_drops_seeded.yaml"


def _hoop_strain(centre, r, N, slack, others=()):
    th = np.linspace(0.0, 2 * np.pi, 4096, endpoint=False)
    X = np.array([centre[0] + r * np.cos(th), centre[1] + r * np.sin(th)])
    w = wrinkle_seed(X, [centre, *others], [N] + [7] * len(others),
                     np.full(th.shape, slack))
    k = np.fft.fftfreq(th.size, d=1.0 / th.size)                   # d_theta, spectral
    dw = np.real(np.fft.ifft(1j * k * np.fft.fft(w)))
    return float(np.mean(0.5 * (dw / r) ** 2)), w


@pytest.mark.parametrize("r, N, slack", [(1.3, 12, 2e-3), (2.0, 19, 5e-4), (0.8, 7, 1e-2)])
def test_the_ansatz_takes_up_the_slack_strain(r, N, slack):
    strain, w = _hoop_strain((0.3, -0.2), r, N, slack)
    assert strain == pytest.approx(slack, rel=1e-9)
    assert np.max(np.abs(w)) == pytest.approx(2 * r * np.sqrt(slack) / N, rel=1e-6)


def test_no_wrinkles_where_taut_or_where_a_drop_has_none():
    assert np.all(wrinkle_amplitude(np.array([1.0, 2.0]), np.array([-1e-3, 0.0]), 9) == 0.0)
    X = np.array([[1.5, 0.0, -0.2], [0.0, 1.5, 0.1]])
    assert np.all(wrinkle_seed(X, [(0.0, 0.0)], [None], np.full(3, 1e-3)) == 0.0)


def test_each_point_is_wrinkled_about_its_nearest_drop():
    c1, c2 = (-2.0, 0.0), (2.0, 0.0)
    X = np.array([[2.0 + 1.2 * np.cos(0.4), -2.0 + 1.1 * np.cos(2.0)],
                  [1.2 * np.sin(0.4), 1.1 * np.sin(2.0)]])
    w = wrinkle_seed(X, [c1, c2], [11, 17], np.full(2, 1e-3))
    assert w[0] == pytest.approx(wrinkle_amplitude(1.2, 1e-3, 17) * np.cos(17 * 0.4))
    assert w[1] == pytest.approx(wrinkle_amplitude(1.1, 1e-3, 11) * np.cos(11 * 2.0))


def test_the_sampler_extrapolates_just_outside_its_mesh_only_when_asked():
    basis = Basis(MeshTri().refined(3), ElementTriP2())
    f = basis.project(lambda x: 1.0 + 2.0 * x[0] - 3.0 * x[1] + x[0] * x[1])
    pts = np.array([[1.01, 0.5, -0.005], [0.5, 1.02, 0.3]])     # just outside [0, 1]^2
    exact = 1.0 + 2.0 * pts[0] - 3.0 * pts[1] + pts[0] * pts[1]
    assert P2Sampler(basis, outside=0.5)(f, pts) == pytest.approx(exact, rel=1e-10)
    with pytest.raises(ValueError, match="outside the mesh"):
        P2Sampler(basis)(f, pts)
    with pytest.raises(ValueError, match="outside the mesh"):     # far outside: refused
        P2Sampler(basis, outside=0.5)(f, np.array([[3.0], [0.5]]))


def _case_file(tmp: Path) -> Path:
    data = yaml.safe_load(CASE.read_text())
    data["output"] = {"fields": False, "pictures": False}
    case = tmp / "two_drops_seeded.yaml"
    case.write_text(yaml.safe_dump(data))
    return case


@pytest.fixture(scope="module")
def pieces(tmp_path_factory):
    """The run's scene, reference (with the tension field), mesh and FvK problem."""
    scene = Scene.from_case(load_case(_case_file(tmp_path_factory.mktemp("pieces"))))
    ctx = SolverContext("auto")
    ref = reference_predictions(scene, ctx, refinement=0.3)
    plan = mesh.plan(scene, ref, refinement=0.3, eps_inv=scene.bendability)
    bundle = mesh.build(scene, ref, plan, allow_coarse=True)
    return scene, ref, make_problem(scene, bundle, ctx)


def test_the_seed_is_the_tension_field_plus_the_wrinkles_asked_for(pieces):
    scene, ref, P = pieces
    tf = ref.tension_field_state
    Q = tf.problem
    u_tf, z_tf = Q.split(tf.x)
    plain = tension_field_seed(P, scene, tf, numbers=[None, None]).x
    # away from the contact lines (the FvK and TFT meshes put different chords there)
    th = np.linspace(0.0, 2 * np.pi, 48, endpoint=False)
    pts = np.hstack([np.array([c[0] + r * np.cos(th), c[1] + r * np.sin(th)])
                     for c in ((-2.0, 0.0), (2.0, 0.0)) for r in (0.6, 1.5, 2.5)]
                    + [np.array([6.0 * np.cos(th), 6.0 * np.sin(th)])])
    zeta = Q.basis_w.probes(pts) @ z_tf
    scale = float(np.max(np.abs(zeta)))
    assert np.max(np.abs(state_sampler(P, plain)(pts) - zeta)) < 2e-2 * scale
    for (uq, bq), (ux, bx) in zip(Q.basis_u.split(u_tf),
                                  P.basis_u.split(P.expand(plain)[: P.Nu])):
        want = bq.probes(pts) @ uq                  # each in-plane component
        assert np.max(np.abs(bx.probes(pts) @ ux - want)) < 2e-2 * np.max(np.abs(want))
    # the wrinkles alone: N = 6 about drop 1, 9 about drop 2 (long enough for this mesh),
    # against the ansatz evaluated with the tension field's own slack strain
    wr = tension_field_seed(P, scene, tf, numbers=[6, 9]).x
    sample = state_sampler(P, wr - plain)
    slack = -wrinkle_indicator(Q, tf.quadrature)
    centres = [(-2.0, 0.0), (2.0, 0.0)]
    t = np.linspace(0.0, 2 * np.pi, 512, endpoint=False)
    for k, N in ((0, 6), (1, 9)):
        cx, cy = centres[k]
        ring = np.array([cx + 1.3 * np.cos(t), cy + 1.3 * np.sin(t)])
        own = np.hypot(ring[0] - cx, ring[1] - cy) < np.hypot(ring[0] + cx, ring[1] - cy)
        got = sample(ring)[own]
        want = wrinkle_seed(ring, centres, [6, 9], Q.basis_w.probes(ring) @ slack)[own]
        assert np.linalg.norm(want) > 0.0
        assert np.linalg.norm(got - want) < 0.2 * np.linalg.norm(want)
        amp = np.abs(np.fft.rfft(sample(ring) * own))
        assert int(np.argmax(amp[2:40])) + 2 == N


@pytest.fixture(scope="module")
def seeded(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("seeded")
    out = tmp / "out"
    rc = main(["run", str(_case_file(tmp)), "--out", str(out), "--quiet", "--refinement",
               "0.3", "--allow-coarse"])
    s = json.loads((out / "summary.json").read_text())
    assert rc == 0, s.get("reason")
    s["_checkpoints"] = json.loads((out / "checkpoints" / "manifest.json").read_text())
    return s


def test_the_seeded_run_ends_at_a_stable_state_below_its_seed(seeded):
    s = seeded
    (ev,) = [e for e in s["events"] if e["event"] == "tension-field start"]
    assert not any(e["event"] in ("onset", "energy gain") for e in s["events"])
    # the seed's numbers are the module's rule applied to this run's own N_CM
    assert ev["seeded_numbers"] == [round(SEED_FACTOR * n) for n in ev["N_cm"]]
    assert all(12 <= n <= 30 for n in ev["seeded_numbers"])
    assert ev["energy"] < ev["energy_seed"] < 0.0
    assert ev["residual"] < 1e-10 and ev["descent_end"] == "newton"
    final = s["stability"]["final_state"]
    assert final["stable"] is True and final["n_negative"] == 0
    assert s["newton_iterations"] == ev["descent_iterations"] > 0
    assert s["initial_state"]["seeded_numbers"] == ev["seeded_numbers"]
    for d in s["drops"]:     # every drop wrinkled, measured about its own centre
        assert d["wrinkles"] is not None and d["wrinkles"]["number"] >= 10
    # the end state is checkpointed (an interruption after the descent loses nothing)
    last = s["_checkpoints"]["steps"][-1]
    assert last["kind"] == "descent" and last["iteration"] == ev["descent_iterations"]
    assert last["residual"] == pytest.approx(ev["residual"])


class _StopAt(Observer):
    def __init__(self, iteration: int):
        self.iteration = iteration

    def on_iteration(self, solver, iteration, info):
        if solver == "descent" and iteration == self.iteration:
            raise KeyboardInterrupt


def test_an_interrupted_descent_resumes_to_the_same_state(seeded, tmp_path, monkeypatch):
    monkeypatch.setattr(solve, "SEED_CHECKPOINT_S", 0.0)     # every iteration
    case, out = _case_file(tmp_path), tmp_path / "out"
    kw = dict(verbose=False, refinement=0.3, allow_coarse=True)
    with pytest.raises(Interrupted):
        pipeline.run(case, out, observers=[_StopAt(6)], **kw)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "interrupted" and s["initial_state"]["seeded_numbers"]
    r = pipeline.run(case, out, resume=True, **kw)
    assert r["resumed"]["from_step"] >= 4
    ev0 = [e for e in seeded["events"] if e["event"] == "tension-field start"][0]
    ev = [e for e in r["events"] if e["event"] == "tension-field start"][0]
    assert ev["energy"] == pytest.approx(ev0["energy"], rel=1e-10)
    assert ev["descent_iterations"] == ev0["descent_iterations"]
    for a, b in zip(r["drops"], seeded["drops"]):
        assert a["T_I"] == pytest.approx(b["T_I"], rel=1e-8)


def test_a_solver_without_inertia_is_refused_before_any_computation(tmp_path, monkeypatch):
    """``linear_solver: auto`` resolves to splu where neither PARDISO nor MUMPS is
    installed: the seeded start's descent needs the inertia, so the run is refused with
    the key path before the tension field is solved."""
    import fvkfem.numerics.context as context
    from fvkfem.errors import InputError

    monkeypatch.setattr(context, "resolve_backend", lambda name: "splu")
    out = tmp_path / "out"
    with pytest.raises(InputError) as info:
        pipeline.run(_case_file(tmp_path), out, verbose=False, refinement=0.3,
                     allow_coarse=True)
    assert info.value.path == "discretization.linear_solver" and "'splu'" in str(info.value)
    assert not (out / "summary.json").exists()
