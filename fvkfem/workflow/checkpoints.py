"""Checkpoints of a continuation: every converged step on disk, and ``--resume``.

:class:`Checkpoints` is an :class:`~fvkfem.numerics.context.Observer` of the path driver:
each ``on_step(step, x, state)`` writes DIR/checkpoints/``step_XXXX.npz`` (the state and
the driver's extra vectors) and rewrites ``manifest.json`` (the case, the mesh key and
fingerprint, the path and events so far, and the driver's resume state), atomically, so
an interrupted run keeps every step it finished. ``load()`` reads the last checkpoint for
``fvkfem run --resume``; a checkpoint of another case (any key) or mesh is refused with
an InputError naming what differs, and the interrupted run's files are left as they were;
damaged checkpoint files are detected (checksums, self-describing step files) and the
run resumes from the last intact step.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any, Callable

import numpy as np

from fvkfem.errors import InputError, NumericalError
from fvkfem.io.results import atomic_write_text, jsonable, save_npz, write_json
from fvkfem.numerics.context import Observer


class CheckpointMismatch(InputError):
    """``--resume`` with a checkpoint of another case or mesh (exit status 2)."""


def clean_events(events: list[dict]) -> list[dict]:
    """Events as JSON-ready dicts (tuples -> lists, eigenvectors dropped)."""
    out = []
    for e in events:
        out.append({k: (list(v) if isinstance(v, tuple) else v) for k, v in e.items()
                    if k not in ("vector",)})
    return out


def mesh_fingerprint(mesh: Any) -> str:
    """SHA-256 (16 hex) of the mesh's vertex coordinates and triangles."""
    h = hashlib.sha256(np.ascontiguousarray(mesh.p, dtype=float).tobytes())
    h.update(np.ascontiguousarray(mesh.t, dtype=np.int64).tobytes())
    return h.hexdigest()[:16]


def case_hash(case_dict: dict) -> str:
    return hashlib.sha256(json.dumps(case_dict, sort_keys=True).encode()).hexdigest()[:16]


def key_differences(a: Any, b: Any, path: str = "") -> list[tuple[str, Any, Any]]:
    """Key paths where two JSON-like values differ: (path, a value, b value)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            p = f"{path}.{k}" if path else str(k)
            if k not in a or k not in b:
                out.append((p, a.get(k, "<absent>"), b.get(k, "<absent>")))
            else:
                out.extend(key_differences(a[k], b[k], p))
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        out = []
        for i, (u, v) in enumerate(zip(a, b)):
            out.extend(key_differences(u, v, f"{path}[{i}]"))
        return out
    return [] if a == b else [(path or "case", a, b)]


def read_outputs(out_dir: Path) -> dict[str, str]:
    """The summary and log of an earlier run in ``out_dir`` (to restore on a refusal)."""
    out = {}
    for name in ("summary.json", "run.log"):
        p = Path(out_dir) / name
        if p.exists():
            out[name] = p.read_text(encoding="utf-8")
    return out


def restore_outputs(out_dir: Path, backup: dict[str, str]) -> None:
    for name, text in backup.items():
        atomic_write_text(Path(out_dir) / name, text)


class Checkpoints(Observer):
    """The checkpoints of a continuation under DIR/checkpoints/ (atomic writes).

    ``step_XXXX.npz`` holds ``x`` of the step, the path's extra vectors (``x_prev`` of
    the secant predictor; ``y``, ``yd`` of the arclength state) and ``meta``: a JSON text
    with everything needed to resume from that step alone (format, case hash, mesh key and
    fingerprint, DOFs, its index, the path's steps and events up to it, and ``state``: the
    driver's scalars). ``manifest.json`` (rewritten after each step, after the step's
    file) indexes them: format, case_hash, the case, the mesh, n_steps, the steps and
    events so far, the last state and the SHA-256 of every step file.

    ``load()`` (``--resume``) verifies before it trusts: a step file that is missing,
    truncated, unreadable, of another case or another step (copied over), or whose
    checksum differs from the manifest's is reported (``damaged``) and the run resumes
    from the last good step; an unreadable manifest is rebuilt from the step files. No
    good step at all: NumericalError (exit 3) naming the files. Another case or mesh:
    CheckpointMismatch (exit 2).

    The path being recorded is declared by :meth:`follow` (how its steps, resume states
    and events become JSON); steps without a resume state (load stepping inside a
    Newton fallback) are not checkpoints.
    """

    FORMAT = 2

    def __init__(self, out: Path, case_dict: dict, parameter: str | None):
        self.dir = Path(out) / "checkpoints"
        self.case = case_dict
        self.key = case_hash(self.case)
        self.parameter = parameter
        self.mesh_key: str | None = None
        self.mesh_fingerprint: str | None = None
        self.dofs: int | None = None
        self.steps: list[dict] = []
        self.prior_events: list[dict] = []
        self.new_events: list[dict] = []
        self.files: list[dict] = []
        self.n = 0
        self.skip = 0
        self.resumed: dict[str, Any] | None = None
        self.damaged: list[str] = []          # what load() found wrong, for the record
        self._step_dict: Callable[[Any], dict] | None = None
        self._state_dict: Callable[[Any], tuple[dict, dict]] | None = None
        self._event_dict: Callable[[dict], dict] = lambda e: e

    # ------------------------------------------------------------------ the path
    def follow(self, step_dict: Callable[[Any], dict],
               state_dict: Callable[[Any], tuple[dict, dict]],
               event_dict: Callable[[dict], dict] = lambda e: e) -> None:
        """Record the path whose steps/states/events these functions turn into JSON
        (``state_dict(state) -> (scalars, arrays)``)."""
        self._step_dict, self._state_dict, self._event_dict = step_dict, state_dict, event_dict

    @property
    def events(self) -> list[dict]:
        """Every event of the path: before the resume, then the new ones."""
        return self.prior_events + clean_events(self.new_events)

    def on_event(self, event: dict) -> None:
        if self._step_dict is not None:
            self.new_events.append(self._event_dict(event))

    def on_step(self, step: Any, x: np.ndarray, state: Any) -> None:
        if self._step_dict is None or state is None:
            return
        if self.skip:
            self.skip -= 1
            return
        self.steps.append(self._step_dict(step))
        scalars, arrays = self._state_dict(state)
        self.save(x, scalars, {k: v for k, v in arrays.items() if v is not None})

    def state_at(self, index: int) -> np.ndarray | None:
        """``x`` of checkpointed step ``index``, verified against the manifest's checksum;
        None if that step's file is missing or damaged (the caller does without it)."""
        if not 0 <= index < self.n:
            return None
        sha = self.files[index].get("sha256") if index < len(self.files) else None
        got = self._read_step(index, sha)
        return None if isinstance(got, str) else got[1]["x"]

    @property
    def last_step(self) -> int | None:
        """Index of the last checkpointed step (None: none yet)."""
        return self.n - 1 if self.n else None

    # ------------------------------------------------------------------ files
    def clear(self) -> None:
        """Remove the checkpoints of an earlier run in this folder."""
        if not self.dir.is_dir():
            return
        for p in list(self.dir.glob("step_*.npz")) + [self.dir / "manifest.json"]:
            if p.exists():
                os.unlink(p)

    def _refuse(self, what: str, path: str, value: Any, allowed: Any) -> None:
        raise CheckpointMismatch(
            f"cannot resume from {self.dir}: {what}; run without --resume to start "
            "afresh (the checkpoints are then replaced), or use another --out",
            path=path, value=value, allowed=f"{allowed!r} (the checkpointed value)")

    def _check_case(self, stored_hash: Any, stored_case: Any) -> None:
        if stored_hash == self.key:
            return
        diffs = key_differences(stored_case, self.case) if stored_case is not None else []
        if not diffs:
            diffs = [("case_hash", stored_hash, self.key)]
        listing = "; ".join(f"{p}: checkpoint {a!r}, case {b!r}" for p, a, b in diffs[:8])
        more = f" (and {len(diffs) - 8} more)" if len(diffs) > 8 else ""
        p0, a0, b0 = diffs[0]
        self._refuse(f"the case differs from the checkpointed one: {listing}{more}",
                     p0, b0, a0)

    def _read_step(self, index: int, sha256: str | None) -> tuple[dict, dict] | str:
        """(meta, arrays) of step ``index``, or what is wrong with its file."""
        path = self.dir / f"step_{index:04d}.npz"
        if not path.is_file():
            return f"{path.name} is missing"
        data = path.read_bytes()
        if sha256 is not None and hashlib.sha256(data).hexdigest() != sha256:
            return f"{path.name} does not match its checksum in the manifest (damaged or " \
                   "replaced)"
        try:
            with np.load(path, allow_pickle=False) as z:
                arrays = {k: np.array(z[k]) for k in z.files}
            meta = json.loads(str(arrays.pop("meta")))
        except Exception as exc:   # any damage of the zip/npy/JSON layers
            return f"{path.name} is unreadable ({type(exc).__name__}: {exc})"
        if meta.get("format") != self.FORMAT or meta.get("index") != index:
            return f"{path.name} is not step {index} of this format (another step's " \
                   "file copied over it?)"
        if "x" not in arrays:
            return f"{path.name} holds no state"
        return meta, arrays

    def load(self) -> dict[str, Any] | None:
        """The last good checkpoint (None if there is none); refuse another case's."""
        mf = self.dir / "manifest.json"
        manifest: dict | None = None
        if mf.exists():
            try:
                manifest = json.loads(mf.read_text(encoding="utf-8"))
                if not isinstance(manifest, dict):
                    raise ValueError("not a JSON object")
            except (OSError, ValueError) as exc:
                self.damaged.append(f"manifest.json is unreadable ({exc}); the step files "
                                    "are read directly")
                manifest = None
        if manifest is not None:
            if manifest.get("format") != self.FORMAT:
                self._refuse(f"checkpoint format {manifest.get('format')!r}, this version "
                             f"writes {self.FORMAT}", "checkpoints.format", self.FORMAT,
                             manifest.get("format"))
            self._check_case(manifest.get("case_hash"), manifest.get("case"))
            files = list(manifest.get("files") or [])
            candidates = [(i, f.get("sha256")) for i, f in enumerate(files)]
        else:
            found = sorted(self.dir.glob("step_*.npz"))
            if not found:
                return None
            candidates = []
            for p in found:
                try:
                    candidates.append((int(p.stem.split("_")[1]), None))
                except (IndexError, ValueError):
                    self.damaged.append(f"{p.name}: not a step file name")
        if not candidates:
            return None
        for index, sha in sorted(candidates, reverse=True):
            got = self._read_step(index, sha)
            if isinstance(got, str):
                self.damaged.append(got)
                continue
            meta, arrays = got
            self._check_case(meta.get("case_hash"), self.case if meta.get("case_hash") ==
                             self.key else None)
            return self._resume_from(index, meta, arrays, manifest)
        raise NumericalError(
            f"cannot resume from {self.dir}: no intact checkpoint ("
            + "; ".join(self.damaged) + "); run without --resume to start afresh",
            files=[f"step_{i:04d}.npz" for i, _ in candidates])

    def _resume_from(self, index: int, meta: dict, arrays: dict,
                     manifest: dict | None) -> dict[str, Any]:
        self.steps = list(meta["steps"])
        self.prior_events = list(meta["events"])
        self.n = index + 1
        self.files = list((manifest or {}).get("files") or [])[:index + 1]
        if len(self.files) < index + 1:    # manifest lost: rebuild the checksums
            self.files = [{"name": f"step_{i:04d}.npz",
                           "sha256": _sha256(self.dir / f"step_{i:04d}.npz")}
                          for i in range(index + 1)]
        self.mesh_key, self.mesh_fingerprint = meta.get("mesh_key"), meta.get("mesh_fingerprint")
        self.dofs = meta.get("dofs")
        x = arrays.pop("x")
        self.resumed = {"index": index, "x": x, "arrays": arrays, "state": meta["state"],
                        "damaged": list(self.damaged)}
        return self.resumed

    def bind(self, mesh_key: str, fingerprint: str, dofs: int) -> None:
        """The mesh of this run; on resume it must be the checkpointed one."""
        if self.resumed is not None:
            for what, mine, theirs in (("mesh_key", mesh_key, self.mesh_key),
                                       ("mesh_fingerprint", fingerprint, self.mesh_fingerprint),
                                       ("dofs", dofs, self.dofs)):
                if mine != theirs:
                    self._refuse(f"the mesh differs from the checkpointed one ({what} "
                                 f"{mine!r} here, {theirs!r} in the checkpoint; the mesh "
                                 "follows discretization.* and --refinement)",
                                 f"mesh.{what}", mine, theirs)
        self.mesh_key, self.mesh_fingerprint, self.dofs = mesh_key, fingerprint, dofs

    def save(self, x: np.ndarray, state: dict, arrays: dict) -> None:
        self.dir.mkdir(parents=True, exist_ok=True)
        name = f"step_{self.n:04d}.npz"
        meta = {"format": self.FORMAT, "index": self.n, "case_hash": self.key,
                "mesh_key": self.mesh_key, "mesh_fingerprint": self.mesh_fingerprint,
                "dofs": self.dofs, "parameter": self.parameter, "steps": self.steps,
                "events": self.events, "state": state}
        save_npz(self.dir / name, x=x, meta=np.array(json.dumps(jsonable(meta))), **arrays)
        self.files = self.files[:self.n] + [{"name": name,
                                             "sha256": _sha256(self.dir / name)}]
        write_json(self.dir / "manifest.json", {
            "format": self.FORMAT, "case_hash": self.key, "mesh_key": self.mesh_key,
            "mesh_fingerprint": self.mesh_fingerprint, "dofs": self.dofs,
            "parameter": self.parameter, "n_steps": self.n + 1, "case": self.case,
            "steps": self.steps, "events": self.events, "state": state,
            "files": self.files})
        self.n += 1


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
