"""Checkpoints that are really damaged on disk (issue 13, item 3): truncated, deleted,
overwritten by another step's file, a truncated manifest, a manifest of another case.

The checkpoint store is driven as a path driver drives it (``on_event`` / ``on_step``),
three steps are written, then the files are corrupted byte by byte; ``load()`` must
report the damage and resume from the last intact step (state and path identical to what
was written at that step), or raise a typed error naming the files — never a traceback.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from fvkfem.errors import NumericalError
from fvkfem.workflow.checkpoints import CheckpointMismatch, Checkpoints

CASE = {"name": "toy", "continuation": {"parameter": "bendability", "start": 10.0}}


def _store(out: Path, case=CASE) -> Checkpoints:
    c = Checkpoints(out, case, "bendability")
    c.follow(lambda step: {"eps_inv": step}, lambda s: ({"s": s}, {"x_prev": None}))
    c.bind("mesh-key", "fingerprint", 3)
    return c


def _write(out: Path, n: int = 3) -> list[np.ndarray]:
    c = _store(out)
    xs = []
    for k in range(n):
        x = np.arange(3.0) + 10 * k
        c.on_event({"event": f"e{k}"})
        c.on_step(float(k), x, float(k) / 10)
        xs.append(x)
    return xs


def _resume(out: Path) -> tuple[Checkpoints, dict]:
    c = _store(out)
    got = c.load()
    return c, got


def test_intact_checkpoints_resume_from_the_last_step(tmp_path):
    xs = _write(tmp_path)
    c, got = _resume(tmp_path)
    assert got["index"] == 2 and not c.damaged
    np.testing.assert_array_equal(got["x"], xs[2])
    assert got["state"] == {"s": 0.2}
    assert [s["eps_inv"] for s in c.steps] == [0.0, 1.0, 2.0]
    assert [e["event"] for e in c.prior_events] == ["e0", "e1", "e2"]


@pytest.mark.parametrize("damage", ["truncate", "delete", "garbage", "copy_other_step"])
def test_damaged_last_step_falls_back_to_the_previous_one(tmp_path, damage):
    xs = _write(tmp_path)
    d = tmp_path / "checkpoints"
    last = d / "step_0002.npz"
    if damage == "truncate":
        last.write_bytes(last.read_bytes()[: len(last.read_bytes()) // 2])
    elif damage == "delete":
        last.unlink()
    elif damage == "garbage":
        last.write_bytes(b"\x00" * 2000)
    else:
        shutil.copy(d / "step_0000.npz", last)
    c, got = _resume(tmp_path)
    assert got["index"] == 1
    np.testing.assert_array_equal(got["x"], xs[1])
    assert got["state"] == {"s": 0.1}
    assert [s["eps_inv"] for s in c.steps] == [0.0, 1.0]          # the path up to step 1
    assert [e["event"] for e in c.prior_events] == ["e0", "e1"]
    assert len(c.damaged) == 1 and "step_0002.npz" in c.damaged[0]
    assert got["damaged"] == c.damaged
    # the next step written after the resume replaces the damaged one consistently
    c.follow(lambda step: {"eps_inv": step}, lambda s: ({"s": s}, {}))
    c.on_step(5.0, xs[2] + 1, 0.5)
    c2, got2 = _resume(tmp_path)
    assert got2["index"] == 2 and not c2.damaged
    np.testing.assert_array_equal(got2["x"], xs[2] + 1)


def test_truncated_manifest_is_rebuilt_from_the_step_files(tmp_path):
    xs = _write(tmp_path)
    mf = tmp_path / "checkpoints" / "manifest.json"
    mf.write_text(mf.read_text()[:40])
    c, got = _resume(tmp_path)
    assert got["index"] == 2
    np.testing.assert_array_equal(got["x"], xs[2])
    assert any("manifest.json is unreadable" in d for d in c.damaged)


def test_every_step_damaged_is_a_typed_error_naming_the_files(tmp_path):
    _write(tmp_path, n=2)
    for p in (tmp_path / "checkpoints").glob("step_*.npz"):
        p.write_bytes(b"not a checkpoint")
    with pytest.raises(NumericalError) as exc:
        _resume(tmp_path)
    msg = str(exc.value)
    assert "step_0000.npz" in msg and "step_0001.npz" in msg and "no intact" in msg


def test_checkpoints_of_another_case_are_refused(tmp_path):
    _write(tmp_path)
    other = {**CASE, "continuation": {"parameter": "bendability", "start": 20.0}}
    c = Checkpoints(tmp_path, other, "bendability")
    with pytest.raises(CheckpointMismatch) as exc:
        c.load()
    assert exc.value.path == "continuation.start"
    # the same with the manifest gone: the step files carry the case hash themselves
    (tmp_path / "checkpoints" / "manifest.json").unlink()
    with pytest.raises(CheckpointMismatch):
        Checkpoints(tmp_path, other, "bendability").load()


def test_manifest_lists_a_checksum_per_step(tmp_path):
    _write(tmp_path)
    m = json.loads((tmp_path / "checkpoints" / "manifest.json").read_text())
    assert [f["name"] for f in m["files"]] == [f"step_{i:04d}.npz" for i in range(3)]
    assert all(len(f["sha256"]) == 64 for f in m["files"])


def test_state_at_reads_an_earlier_step_and_refuses_a_damaged_one(tmp_path):
    """``state_at`` (the energy gain's start on the unwrinkled branch) returns the state
    written at that step, and None for a step whose file no longer matches its checksum."""
    xs = _write(tmp_path)
    c, _ = _resume(tmp_path)
    np.testing.assert_array_equal(c.state_at(0), xs[0])
    np.testing.assert_array_equal(c.state_at(1), xs[1])
    assert c.state_at(3) is None and c.state_at(-1) is None
    f = tmp_path / "checkpoints" / "step_0001.npz"
    shutil.copyfile(tmp_path / "checkpoints" / "step_0000.npz", f)
    assert c.state_at(1) is None
