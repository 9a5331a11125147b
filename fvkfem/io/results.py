"""Run records: ``summary.json``, the log, checkpoints -- written so nothing is lost.

Every write is atomic (temporary file + ``os.replace``), so an interrupted run leaves the
previous complete file, never a truncated one. The summary is written as soon as the run
starts (``converged: false, status: running``) and rewritten after every phase.
"""

from __future__ import annotations

import json
import math
import os
import platform
import socket
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fvkfem.io.fields import atomic_path

#: keys every summary.json carries (design contract, "Interfaces")
SUMMARY_KEYS: tuple[str, ...] = (
    "converged", "dofs", "wall_time_s", "newton_iterations", "center_deflection",
    "T_I", "T_O", "phi", "wrinkles", "theory", "diagnostics",
)


def jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays and non-finite floats into strict JSON values.

    Non-finite numbers become ``null`` (JSON has no NaN); callers are expected to put a
    diagnostic next to any such value, so nothing is silently wrong.
    """
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (same-directory temp file + rename).

    The file gets the usual permissions (0666 minus the umask), like the pictures.
    """
    with atomic_path(Path(path), ".tmp") as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())


def write_json(path: Path, data: Any) -> None:
    """Atomically write strict JSON (no NaN/Infinity)."""
    atomic_write_text(Path(path), json.dumps(jsonable(data), indent=2, allow_nan=False) + "\n")


def save_npz(path: Path, **arrays: Any) -> None:
    """Atomically save arrays (checkpoints, profiles) as ``.npz`` (0666 minus the umask)."""
    with atomic_path(Path(path), ".npz") as tmp:
        np.savez(tmp, **arrays)


def machine_info() -> dict[str, Any]:
    """What the run ran on (for reports): host, CPU count, Python and key library versions."""
    info: dict[str, Any] = {
        "platform": platform.platform(),
        "python": platform.python_version(),
        "cpu_count": os.cpu_count(),
    }
    for mod in ("numpy", "scipy", "skfem", "gmsh", "meshio"):
        try:
            info[mod] = __import__(mod).__version__
        except Exception:  # pragma: no cover - optional
            info[mod] = None
    try:
        with open("/proc/meminfo") as fh:
            kb = int(fh.readline().split()[1])
        info["memory_gb"] = round(kb / 1024**2, 1)
    except OSError:  # pragma: no cover
        pass
    return info


@dataclass
class RunRecord:
    """The output folder of one run: summary, log, phase timings, diagnostics.

    Usage::

        rec = RunRecord(out_dir, name="quickstart")
        with rec.phase("mesh"):
            ...
        rec.update(T_I=..., converged=True)
        rec.finish()
    """

    out_dir: Path
    name: str = "run"
    verbose: bool = True
    summary: dict[str, Any] = field(default_factory=dict)
    #: wall time of the earlier processes of this run (a resumed run adds its own)
    prior_wall_s: float = 0.0
    _t0: float = field(default_factory=time.perf_counter)

    def __post_init__(self) -> None:
        self.out_dir = Path(self.out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.summary = {
            "name": self.name,
            "status": "running",
            "reason": None,
            "converged": False,
            "dofs": None,
            "wall_time_s": 0.0,
            "newton_iterations": None,
            "center_deflection": None,
            "T_I": None,
            "T_O": None,
            "phi": None,
            "phi_method": None,
            "wrinkles": None,
            "theory": None,
            "diagnostics": [],
            "timings_s": {},
            "machine": machine_info(),
            "process": {"host": socket.gethostname(), "pid": os.getpid()},
        }
        self.current_phase: str | None = None
        self._log_path = self.out_dir / "run.log"
        self._log_path.write_text("")
        self.write()

    # -- logging -------------------------------------------------------------------
    def log(self, message: str) -> None:
        """Append a time-stamped line to ``run.log`` (and echo it when verbose)."""
        line = f"[{time.perf_counter() - self._t0:9.2f} s] {message}"
        with open(self._log_path, "a", encoding="utf-8") as fh:
            fh.write(line + "\n")
        if self.verbose:
            print(line, flush=True)

    def diagnose(self, message: str) -> None:
        """Record a diagnostic string in the summary (and the log)."""
        if message not in self.summary["diagnostics"]:
            self.summary["diagnostics"].append(message)
        self.log(f"diagnostic: {message}")

    # -- phases ----------------------------------------------------------------------
    def phase(self, name: str) -> "_Phase":
        """Context manager timing one phase; the summary is rewritten when it ends."""
        return _Phase(self, name)

    # -- summary ---------------------------------------------------------------------
    def update(self, **values: Any) -> None:
        """Merge values into the summary and rewrite ``summary.json`` atomically."""
        self.summary.update(values)
        self.write()

    def write(self) -> None:
        """Rewrite ``summary.json``: ``wall_time_s`` counts every process of the run
        (``prior_wall_s`` + this one), ``wall_time_this_process_s`` this one only."""
        now = time.perf_counter() - self._t0
        self.summary["wall_time_s"] = self.prior_wall_s + now
        if self.prior_wall_s:
            self.summary["wall_time_this_process_s"] = now
        write_json(self.out_dir / "summary.json", self.summary)

    def finish(self, status: str = "ok", reason: str | None = None) -> dict[str, Any]:
        """Final write: ``status`` is ok | failed | interrupted."""
        self.summary["status"] = status
        self.summary["reason"] = reason
        if status != "ok":
            self.summary["converged"] = False
        self.write()
        self.log(f"finished: {status}" + (f" ({reason})" if reason else ""))
        return self.summary


class _Phase:
    def __init__(self, rec: RunRecord, name: str):
        self.rec, self.name = rec, name

    def __enter__(self) -> "_Phase":
        self.t = time.perf_counter()
        self.rec.current_phase = self.name
        self.rec.log(f"{self.name} ...")
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        dt = time.perf_counter() - self.t
        timings = self.rec.summary["timings_s"]
        timings[self.name] = timings.get(self.name, 0.0) + dt
        self.rec.log(f"{self.name} done in {dt:.2f} s" + ("" if exc is None else " (failed)"))
        if exc is None:
            self.rec.current_phase = None
        self.rec.write()


def process_alive(host: str | None, pid: int | None) -> bool:
    """Whether process ``pid`` runs on ``host`` (another host: cannot tell, assume so)."""
    if host != socket.gethostname():
        return True
    try:
        os.kill(int(pid), 0)
    except (OSError, TypeError, ValueError):
        return False
    return True


def abandoned_run(out_dir: Path) -> dict[str, Any] | None:
    """The summary of an earlier run in ``out_dir`` left at ``status: running`` by a
    process that no longer exists (killed: SIGKILL, power loss, out of memory), else
    None. Its ``process`` entry names the dead process."""
    p = Path(out_dir) / "summary.json"
    try:
        old = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(old, dict) or old.get("status") != "running":
        return None
    proc = old.get("process") or {}
    if proc and process_alive(proc.get("host"), proc.get("pid")):
        return None
    return old
