"""Provenance of a run folder: the source hash, the run key and the cache stamp.

A run is reproducible from three things: the case text, the code that ran it and the run
options that change the result. Its **key** is the SHA-256 of the three:

* :func:`source_hash` — SHA-256 over the package's source files (every
  ``fvkfem/**/*.py``, sorted by their path relative to the package root, each hashed as
  path + NUL + content), computed once per process and root;
* :func:`run_key` — SHA-256 of (case text, source hash, the options as sorted JSON).

A finished run writes its :class:`Stamp` (``provenance.json``: key, source hash, options,
status, when it was computed and finished (UTC), its wall time, host, pid, the thread pools
it ran with, and the git commit of the source tree with a ``dirty`` flag, from
:func:`git_state`). :func:`cached_summary` applies
the reuse policy: a run folder is reused when its stamp carries the same key and its
summary is finished (``status: ok``, or ``failed`` with the typed error's reason); a run
left ``running`` or ``interrupted`` (killed, stopped) is run again. Any code change
changes the key, so a cache never outlives the code that filled it.
"""

from __future__ import annotations

import datetime as _dt
import functools
import hashlib
import json
import os
import socket
import subprocess
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Mapping

from .results import write_json

#: the package root whose sources :func:`source_hash` hashes by default
PACKAGE_ROOT = Path(__file__).resolve().parents[1]
#: name of the stamp a finished run leaves in its folder
STAMP = "provenance.json"
#: summary statuses a cache may serve (a run that finished, well or with a typed error)
FINISHED = ("ok", "failed")


@functools.lru_cache(maxsize=None)
def _hash_tree(root: str) -> str:
    base = Path(root)
    h = hashlib.sha256()
    for p in sorted(base.rglob("*.py"), key=lambda q: q.relative_to(base).as_posix()):
        if "__pycache__" in p.parts:
            continue
        h.update(p.relative_to(base).as_posix().encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def source_hash(root: str | Path | None = None) -> str:
    """SHA-256 of every ``*.py`` under ``root`` (default: the fvkfem package), path +
    content in sorted path order; computed once per process for each root, together
    with :func:`git_state`: a run's stamp names the commit of the sources it hashed at
    its start, not the commit the checkout has moved to by the time it ends."""
    r = str(Path(root).resolve() if root is not None else PACKAGE_ROOT)
    _git_tree(r)
    return _hash_tree(r)


@functools.lru_cache(maxsize=None)
def _git_tree(root: str) -> tuple[str | None, bool | None]:
    def git(*args: str) -> str | None:
        try:
            r = subprocess.run(["git", "-C", root, *args], capture_output=True, text=True,
                               timeout=30, stdin=subprocess.DEVNULL)
        except (OSError, subprocess.SubprocessError):
            return None
        return r.stdout if r.returncode == 0 else None

    tracked = git("ls-files", "--", "*.py")
    if not tracked or not tracked.strip():      # not a checkout, or the sources untracked
        return None, None
    head = git("rev-parse", "HEAD")
    if head is None:
        return None, None
    status = git("status", "--porcelain", "--untracked-files=all", "--", "*.py")
    return head.strip(), (bool(status.strip()) if status is not None else None)


def git_state(root: str | Path | None = None) -> tuple[str | None, bool | None]:
    """(commit, dirty) of the source tree at ``root`` (default: the fvkfem package).

    ``commit``: ``git -C root rev-parse HEAD``; ``dirty``: whether ``git status
    --porcelain`` lists a changed or untracked ``*.py`` under ``root`` (the files
    :func:`source_hash` hashes). Both None when ``root`` is not a git checkout whose
    sources are tracked (an installed wheel, no git). Computed once per process and root,
    like :func:`source_hash`.
    """
    return _git_tree(str(Path(root).resolve() if root is not None else PACKAGE_ROOT))


#: environment variable naming the folder of the study/validation run cache
CACHE_ENV = "FVKFEM_CACHE"


def cache_root(kind: str) -> Path:
    """Folder of the run cache ``kind`` (e.g. ``validation``): ``$FVKFEM_CACHE/kind``,
    else ``$XDG_CACHE_HOME/fvkfem/kind``, else ``~/.cache/fvkfem/kind`` — a per-user
    place that survives reboots (not the shared system temp folder). What it holds is
    only ever served under a matching :func:`run_key`, i.e. by the same code."""
    base = os.environ.get(CACHE_ENV)
    if base:
        root = Path(base)
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        root = (Path(xdg) if xdg else Path.home() / ".cache") / "fvkfem"
    return root / kind


def utc_now() -> str:
    """The current date and time in UTC, ISO 8601 to the second."""
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def run_key(case_text: str, options: Mapping[str, Any] | None = None, *,
            source: str | None = None) -> str:
    """SHA-256 of (case text, source hash, result-changing options as sorted JSON)."""
    h = hashlib.sha256()
    for part in (case_text, source if source is not None else source_hash(),
                 json.dumps(dict(options or {}), sort_keys=True, default=str)):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()


@dataclass
class Stamp:
    """Where a finished run came from (``provenance.json`` in its folder)."""

    key: str
    source_hash: str
    options: dict[str, Any]
    status: str
    finished: str            # ISO 8601 date and time (UTC)
    wall_s: float
    host: str
    pid: int
    threads: dict[str, int] | None = None   # thread pools the run saw (MKL, OpenBLAS)
    commit: str | None = None     # git commit of the source tree (None: not a checkout)
    dirty: bool | None = None     # uncommitted changes to its *.py when it ran
    computed: str | None = None   # ISO 8601 date and time (UTC) the run started

    @classmethod
    def now(cls, key: str, options: Mapping[str, Any], status: str,
            wall_s: float, threads: Mapping[str, int] | None = None, *,
            started: str | None = None) -> "Stamp":
        """The stamp of a run that finishes now (``started``: :func:`utc_now` at its
        start; default now minus ``wall_s``)."""
        end = _dt.datetime.now(_dt.timezone.utc)
        if started is None:
            started = (end - _dt.timedelta(seconds=float(wall_s))).isoformat(
                timespec="seconds")
        commit, dirty = git_state()
        return cls(key, source_hash(), dict(options), status,
                   end.isoformat(timespec="seconds"), float(wall_s),
                   socket.gethostname(), os.getpid(),
                   dict(threads) if threads is not None else None,
                   commit, dirty, started)

    def write(self, folder: Path) -> None:
        write_json(Path(folder) / STAMP, asdict(self))

    @classmethod
    def read(cls, folder: Path) -> "Stamp | None":
        try:
            data = json.loads((Path(folder) / STAMP).read_text(encoding="utf-8"))
            return cls(**data)
        except (OSError, ValueError, TypeError):
            return None


def describe(provenance: Mapping[str, Any]) -> str:
    """One line naming a run from its stamp (or a summary's ``provenance``): its key,
    the commit it was computed with and the date, e.g. ``run 3f2a9c0e1b7d of commit
    9a05119c1d2e (dirty), computed 2026-12-17T17:30:00+00:00``."""
    key = str(provenance.get("key") or "?")[:12]
    commit = provenance.get("commit")
    code = (f"commit {commit[:12]}" + (" (dirty)" if provenance.get("dirty") else "")
            if commit else "source " + str(provenance.get("source_hash") or "?")[:12])
    when = provenance.get("computed") or provenance.get("finished") or "an unknown date"
    return f"run {key} of {code}, computed {when}"


def cached_summary(folder: Path, key: str) -> dict[str, Any] | None:
    """The finished summary of the run in ``folder`` if its stamp has ``key`` (else None).

    The returned summary carries ``provenance``: the stamp and ``reused: true``.
    """
    folder = Path(folder)
    stamp = Stamp.read(folder)
    if stamp is None or stamp.key != key:
        return None
    try:
        summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(summary, dict) or summary.get("status") not in FINISHED:
        return None
    if summary.get("status") == "failed" and not summary.get("reason"):
        return None
    summary["provenance"] = {**asdict(stamp), "reused": True, "folder": str(folder)}
    return summary
