"""One run folder of a study: case text in, summary out, cached by its provenance key.

:func:`run_folder` is the unit of work every study hands out (to this process or to a
dask worker, :mod:`fvkfem.studies.executor`): it writes the case text to
``FOLDER/case.yaml``, looks the run up in the cache (:mod:`fvkfem.io.provenance`: the key
is the case text, the package's source hash and the result-changing options), else runs
the case through :func:`fvkfem.pipeline.run` into ``FOLDER`` and stamps it. A run that
fails with a typed error (:class:`fvkfem.errors.FvkError`) is a result: its summary says
``status: failed`` with the reason, and it is cached like a success. An unexpected
exception (a bug) is returned as ``status: failed`` too, so one point never stops a
study, but it is not cached (the next attempt runs again).

Another live process on this machine running the very same folder (its ``running.pid``
names it and its log is fresh) is waited for, then its result reused.

A run that was interrupted (a signal, or its process killed) is resumed, not recomputed,
when it was started under the same key (``FOLDER/partial.json``: the key, the first
part's start, the parts so far and their wall time) and left checkpoints: the pipeline
continues from the last one (:func:`fvkfem.pipeline.run` with ``resume``), so a study
longer than one process's life (a validation case of several hours) is computed in parts
by the same code. The provenance then says ``parts`` and the first start; the wall time
is that of all parts (a killed part counts up to its last checkpoint's summary). Without
checkpoints, or under another key, the folder is run again from the start; so it is when
the pipeline refuses the checkpoints as another case's or mesh's
(:class:`fvkfem.workflow.checkpoints.CheckpointMismatch`): that is not the run's result,
and the fresh run's summary says why it started again.
"""

from __future__ import annotations

import json
import os
import socket
import time
import traceback
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

from threadpoolctl import threadpool_info, threadpool_limits

from fvkfem.errors import FvkError, Interrupted
from fvkfem.io.provenance import FINISHED, Stamp, cached_summary, git_state, run_key, utc_now
from fvkfem.io.results import atomic_write_text, write_json
from fvkfem.pipeline import run
from fvkfem.workflow.checkpoints import CheckpointMismatch

from .onset import plan

#: a fresh log younger than this [s] marks another live process's run as still going
LIVE_LOG_S = 900.0
#: polling interval while waiting for another process's run [s]
WAIT_S = 15.0
#: the record of a run started under a key and not yet finished (see the module docstring)
PARTIAL = "partial.json"

#: the provenance of every run folder served inside :func:`recording` (None: not recorded)
_RECORDS: ContextVar["list[dict[str, Any]] | None"] = ContextVar("fvkfem_run_records",
                                                                 default=None)
#: inside ``recording(fresh=True)``: every run and plan recomputes, whatever the cache holds
_FRESH: ContextVar[bool] = ContextVar("fvkfem_fresh_runs", default=False)


def fresh_requested() -> bool:
    """Inside ``recording(fresh=True)`` (``fvkfem validate --fresh``): results derived from
    runs must be recomputed too, not read from their own caches."""
    return _FRESH.get()


def _wait(seconds: float) -> None:
    """Pause while another live process runs the same folder (one place to observe it)."""
    time.sleep(seconds)


@contextmanager
def recording(*, fresh: bool = False) -> Iterator[list[dict[str, Any]]]:
    """Collect the ``provenance`` of every :func:`run_folder` call made inside (computed
    on this run, or reused: key, commit, dates, wall time, folder), in call order; with
    ``fresh`` every run inside recomputes (``fvkfem validate --fresh``). Used by the
    validation runner to say where each case's numbers come from; nests (the inner
    recorder collects, the outer one does not see the inner runs)."""
    records: list[dict[str, Any]] = []
    tok_r = _RECORDS.set(records)
    tok_f = _FRESH.set(fresh or _FRESH.get())
    try:
        yield records
    finally:
        _FRESH.reset(tok_f)
        _RECORDS.reset(tok_r)


@dataclass(frozen=True)
class RunTask:
    """One run of a study: its case text, its folder and the options of the run.

    ``options`` are those that change the result (they enter the key):
    ``allow_coarse``. ``fresh``: recompute even when the cache has the run. ``kind``:
    ``run`` (the pipeline) or ``plan`` (the onset plan of a sector scan,
    :func:`fvkfem.studies.onset.plan`, cached as ``FOLDER/plan.json``).
    """

    case_text: str
    folder: str
    options: dict[str, Any] = field(default_factory=dict)
    fresh: bool = False
    label: str = ""
    kind: str = "run"

    @property
    def key(self) -> str:
        return run_key(self.case_text, self.options)


def execute(task: RunTask) -> dict[str, Any]:
    """Run ``task`` (a picklable top-level function: the dask task of every study).

    ``FVKFEM_THREADS`` in the environment (set by :class:`fvkfem.studies.executor.
    DaskExecutor` on its workers): every loaded thread pool (MKL, which PARDISO uses, and
    OpenBLAS) is limited to that many threads for the run; the stamp records the pools.
    """
    if task.kind == "plan":
        return plan_folder(task.case_text, Path(task.folder), fresh=task.fresh)
    limit = os.environ.get("FVKFEM_THREADS")
    if not limit:
        return run_folder(task.case_text, Path(task.folder), options=task.options,
                          fresh=task.fresh)
    with threadpool_limits(limits=int(limit)):
        return run_folder(task.case_text, Path(task.folder), options=task.options,
                          fresh=task.fresh)


def run_folder(case_text: str, folder: Path, *, options: dict[str, Any] | None = None,
               fresh: bool = False, verbose: bool = False) -> dict[str, Any]:
    """The summary of the case ``case_text`` run in ``folder`` (see the module docstring).

    The summary carries ``provenance``: the key, the date, the wall time and whether it
    was ``reused`` from the cache; inside :func:`recording` it is also recorded there.
    """
    summary = _run_folder(case_text, Path(folder), dict(options or {}),
                          fresh or _FRESH.get(), verbose)
    records = _RECORDS.get()
    if records is not None:
        records.append(dict(summary.get("provenance") or {}))
    return summary


def _run_folder(case_text: str, folder: Path, options: dict[str, Any], fresh: bool,
                verbose: bool) -> dict[str, Any]:
    folder.mkdir(parents=True, exist_ok=True)
    key = run_key(case_text, options)
    case_path = folder / "case.yaml"
    log_file, owner = folder / "run.log", folder / "running.pid"
    while not fresh and Stamp.read(folder) is None and log_file.is_file() and \
            _alive(owner) and time.time() - log_file.stat().st_mtime < LIVE_LOG_S:
        _wait(WAIT_S)
    if not fresh:
        hit = cached_summary(folder, key)
        if hit is not None:
            return hit
    prior = None if fresh else _resumable(folder, key)
    (folder / "provenance.json").unlink(missing_ok=True)
    atomic_write_text(case_path, case_text)
    atomic_write_text(owner, f"{socket.gethostname()} {os.getpid()}")
    t0, started = time.perf_counter(), utc_now()
    part = {"key": key, "started": prior["started"] if prior else started,
            "parts": (prior["parts"] if prior else 0) + 1,
            "wall_s": max(float(prior.get("wall_s") or 0.0), _summary_wall(folder))
            if prior else 0.0}
    write_json(folder / PARTIAL, part)
    cacheable = True

    def run_case(resume: bool) -> dict[str, Any]:
        return run(case_path, folder, verbose=verbose,
                   allow_coarse=bool(options.get("allow_coarse", False)), resume=resume)

    try:
        try:
            summary = run_case(prior is not None)
        except CheckpointMismatch as exc:
            if prior is None:
                raise
            # checkpoints the pipeline will not resume: start again, as without them
            t0, started = time.perf_counter(), utc_now()
            part = {"key": key, "started": started, "parts": 1, "wall_s": 0.0}
            write_json(folder / PARTIAL, part)
            summary = run_case(False)
            summary.setdefault("diagnostics", []).append(
                f"study run: the interrupted run's checkpoints were refused ({exc}); this "
                "run started from the beginning")
            write_json(folder / "summary.json", summary)
    except Interrupted:
        write_json(folder / PARTIAL, {**part, "wall_s": part["wall_s"] +
                                      time.perf_counter() - t0})
        raise
    except FvkError as exc:
        summary = _failed_summary(folder, f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # a bug in one point must not stop the study
        cacheable = False
        summary = _failed_summary(folder, f"internal error (please report): "
                                          f"{type(exc).__name__}: {exc}",
                                  trace=traceback.format_exc())
    finally:
        owner.unlink(missing_ok=True)
    wall = part["wall_s"] + time.perf_counter() - t0
    resumed = {"parts": part["parts"], "first_started": part["started"]} \
        if part["parts"] > 1 else {}
    if cacheable:
        threads = {p["internal_api"]: p["num_threads"] for p in threadpool_info()}
        stamp = Stamp.now(key, options, str(summary.get("status")), wall, threads,
                          started=part["started"])
        stamp.write(folder)
        (folder / PARTIAL).unlink(missing_ok=True)
        summary["provenance"] = {**stamp.__dict__, "reused": False, "folder": str(folder),
                                 **resumed}
    else:
        summary["provenance"] = {"key": key, "reused": False, "folder": str(folder),
                                 "wall_s": wall, "cached": False, **resumed}
    return summary


def _resumable(folder: Path, key: str) -> dict[str, Any] | None:
    """The interrupted run of ``key`` in ``folder`` that left checkpoints (its
    ``partial.json``), else None (nothing to resume: run from the start)."""
    try:
        part = json.loads((folder / PARTIAL).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(part, dict) or part.get("key") != key or \
            not (folder / "checkpoints" / "manifest.json").is_file():
        return None
    return part


def _summary_wall(folder: Path) -> float:
    """The wall time the folder's (interrupted) summary accounts for [s], 0 if unknown."""
    try:
        return float(json.loads((folder / "summary.json").read_text())["wall_time_s"])
    except (OSError, ValueError, KeyError, TypeError):
        return 0.0


def plan_folder(case_text: str, folder: Path, *, fresh: bool = False) -> dict[str, Any]:
    """The onset plan of a sector scan of ``case_text`` (cached in ``FOLDER/plan.json``
    under its provenance key); a typed error is returned as ``status: failed``."""
    folder = Path(folder)
    key = run_key(case_text, {"plan": "onset"})
    path = folder / "plan.json"
    if not (fresh or _FRESH.get()):
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
            if old.get("provenance", {}).get("key") == key and old.get("status") in FINISHED:
                old["provenance"]["reused"] = True
                return old
        except (OSError, ValueError, AttributeError):
            pass
    t0, started = time.perf_counter(), utc_now()
    try:
        out = {"status": "ok", **plan(case_text)}
    except FvkError as exc:
        out = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}"}
    commit, dirty = git_state()
    out["provenance"] = {"key": key, "wall_s": time.perf_counter() - t0, "reused": False,
                         "computed": started, "commit": commit, "dirty": dirty}
    write_json(path, out)
    return out


def _failed_summary(folder: Path, reason: str, trace: str | None = None) -> dict[str, Any]:
    """The run's own failed summary when the pipeline wrote one, else a minimal one
    (an input error is raised before the run's record exists)."""
    p = folder / "summary.json"
    try:
        s = json.loads(p.read_text(encoding="utf-8"))
        if isinstance(s, dict) and s.get("status") == "failed":
            if trace:
                s["traceback"] = trace
            return s
    except (OSError, ValueError):
        pass
    s = {"status": "failed", "reason": reason, "converged": False}
    if trace:
        s["traceback"] = trace
    write_json(p, s)
    return s


def _alive(pid_file: Path) -> bool:
    """Whether the process named in ``pid_file`` (``host pid``) still runs on this host."""
    try:
        host, pid = pid_file.read_text().split()
        if host != socket.gethostname():
            return True            # another machine's run: cannot tell, assume alive
        os.kill(int(pid), 0)
        return True
    except (OSError, ValueError):
        return False
