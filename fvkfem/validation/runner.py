"""Run the registered validation cases and write ``validation/REPORT.md``.

A check is a function ``check(case: ValidationCase, quick: bool, figdir: Path) ->
CheckResult``; it measures, compares with its reference and says pass or fail. A check
that raises is reported as an error (a failure), never skipped.

Provenance: each case runs inside :func:`fvkfem.studies.runs.recording`, which collects
the provenance of every study run folder the check used — computed on this run, or
reused from the cache (keyed on the case text and the hash of the package's source, so
only a run of the same code is reused) with the commit, date and wall time of the run
that computed it. The report says, per case, which it was; ``fresh=True``
(``fvkfem validate --fresh``) recomputes everything.
"""

from __future__ import annotations

import importlib
import os
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from fvkfem.io.plots import save_pyplot_figure
from fvkfem.io.provenance import git_state, utc_now
from fvkfem.io.results import machine_info, write_json
from fvkfem.studies.runs import recording
from fvkfem.validation.registry import REGISTERED, VALIDATION_DIR, ValidationCase, load_case


@dataclass
class CheckResult:
    """Outcome of one validation case."""

    passed: bool
    summary: str
    tables: list[tuple[str, list[dict[str, Any]]]] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)
    measured: dict[str, Any] = field(default_factory=dict)
    wall_time_s: float = 0.0
    provenance: dict[str, Any] = field(default_factory=dict)


def case_provenance(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Where a case's numbers come from, from the provenance of its study runs:
    counts of runs computed on this run and reused, and for the reused ones the commits
    (``dirty`` marked), the dates they were computed and their summed wall time."""
    reused = [r for r in records if r.get("reused")]
    fresh = [r for r in records if not r.get("reused")]
    commits = sorted({(str(r.get("commit") or "unknown")[:12] +
                       (" (dirty)" if r.get("dirty") else "")) for r in reused})
    dates = sorted(str(r.get("computed") or r.get("finished") or "?") for r in reused)
    parts = [r for r in fresh if int(r.get("parts") or 1) > 1]
    return {"runs": len(records), "computed": len(fresh), "reused": len(reused),
            "resumed": len(parts),
            "resumed_first_started": min((str(r.get("first_started")) for r in parts),
                                         default=None),
            "computed_wall_s": sum(float(r.get("wall_s") or 0.0) for r in fresh),
            "reused_wall_s": sum(float(r.get("wall_s") or 0.0) for r in reused),
            "reused_commits": commits,
            "reused_dates": [dates[0], dates[-1]] if dates else []}


def provenance_text(p: dict[str, Any]) -> str:
    """One cell of the report's provenance column."""
    resumed = ""
    if p.get("resumed"):
        resumed = (f"; {p['resumed']} of them resumed from the checkpoints of an earlier, "
                   f"interrupted process of the same code (first started "
                   f"{p['resumed_first_started']})")
    if not p.get("reused"):
        n = p.get("runs", 0)
        return "computed on this run" + (f" ({n} run{'s' * (n != 1)})" if n else "") \
            + resumed
    d0, d1 = p["reused_dates"]
    when = d0 if d0 == d1 else f"{d0} to {d1}"
    text = (f"reused {p['reused']} of {p['runs']} runs from commit "
            f"{', '.join(p['reused_commits'])}, computed {when}, their wall time "
            f"{p['reused_wall_s']:.0f} s")
    if p.get("computed"):
        text += f"; {p['computed']} computed on this run" + resumed
    return text


def save_figure(fig: Any, figdir: Path, name: str, dpi: int = 120) -> Path:
    """Save a check's matplotlib figure as ``figdir/name.png`` (folder made), close it."""
    return save_pyplot_figure(fig, Path(figdir) / f"{name}.png", dpi=dpi)


def _resolve(spec: str) -> Callable[..., CheckResult]:
    mod, _, fn = spec.partition(":")
    return getattr(importlib.import_module(mod), fn)


def run_case(case: ValidationCase, quick: bool, figdir: Path, *,
             fresh: bool = False) -> CheckResult:
    """Run one case's check, recording the provenance of the study runs it used."""
    t0 = time.perf_counter()
    with recording(fresh=fresh) as records:
        try:
            res = _resolve(case.check)(case, quick, figdir)
        except Exception as exc:  # a crashing check is a failed requirement, with its cause
            res = CheckResult(False, f"ERROR: {type(exc).__name__}: {exc}",
                              measured={"traceback": traceback.format_exc()})
    res.wall_time_s = time.perf_counter() - t0
    res.provenance = case_provenance(records)
    return res


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, bool):
        return "yes" if v else "no"
    return str(v)


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """A GitHub-markdown table from a list of dicts (keys of the first row)."""
    if not rows:
        return "_(no rows)_\n"
    keys = list(rows[0])
    out = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    out += ["| " + " | ".join(_fmt(r.get(k, "")) for k in keys) + " |" for r in rows]
    return "\n".join(out) + "\n"


def write_report(results: list[tuple[ValidationCase, CheckResult]], quick: bool,
                 path: Path, wall: float, *, fresh: bool = False,
                 started: str | None = None, not_run: list[str] | None = None) -> None:
    info = machine_info()
    n_pass = sum(r.passed for _, r in results)
    commit, dirty = git_state()
    code = (f"commit {commit[:12]}" + (" with uncommitted changes" if dirty else "")
            if commit else "a source tree outside git")
    reused = [c.name for c, r in results if r.provenance.get("reused")]
    resumed = [c.name for c, r in results if r.provenance.get("resumed")]
    command = ("fvkfem validate" + (" --quick" if quick else "") +
               (" --fresh" if fresh else "") +
               "".join(f" --case {c.name}" for c, _ in results if not_run))
    lines = [
        "# fvkfem validation report",
        "",
        f"Mode: {'quick' if quick else 'full'}; {n_pass}/{len(results)} requirements pass; "
        f"total wall time {wall:.1f} s.",
        "",
        "Machine: " + ", ".join(f"{k} {v}" for k, v in info.items()),
        "",
        f"Generated by `{command}` at {code}, started {started or utc_now()}.",
        "",
        ("Provenance: every number below was computed on this run." if not reused else
         f"Provenance: {len(results) - len(reused)} of {len(results)} cases were computed "
         f"entirely on this run; {len(reused)} ({', '.join(reused)}) reused cached runs "
         "of the same code (cache key: case text + hash of the package source), named in "
         "the provenance column with the commit, date and wall time that computed them; "
         "`fvkfem validate --fresh` recomputes them."),
        *([f"Some runs of {', '.join(resumed)} were resumed from the checkpoints of an "
           "earlier, interrupted process of the same code (same cache key); the "
           "provenance column says how many.", ""] if resumed else [""]),
        *([f"Not run by this command (not selected): {', '.join(not_run)} — this report "
           "makes no statement about them.", ""] if not_run else []),
        "## Requirements",
        "",
        "| case | requirement | source | result | time [s] | provenance |",
        "|---|---|---|---|---|---|",
    ]
    for case, r in results:
        lines.append(f"| {case.name} | {case.requirement} | {case.source} | "
                     f"{'PASS' if r.passed else 'FAIL'}: {r.summary} | {r.wall_time_s:.2f} | "
                     f"{provenance_text(r.provenance)} |")
    for case, r in results:
        lines += ["", f"## {case.name}", "", f"*Requirement:* {case.requirement}", "",
                  f"*Source:* {case.source}", "", f"*Outcome:* {'PASS' if r.passed else 'FAIL'}"
                  f" — {r.summary}", "", f"*Provenance:* {provenance_text(r.provenance)}", ""]
        for title, rows in r.tables:
            lines += [f"**{title}**", "", markdown_table(rows)]
        for fig in r.figures:
            rel = Path(os.path.relpath(Path(fig).resolve(), path.parent.resolve()))
            lines += [f"![{case.name}]({rel.as_posix()})", ""]
    bench_dir = path.parent / "benchmarks"
    bench = sorted(bench_dir.glob("*.md")) if bench_dir.is_dir() else []
    if bench:
        lines += ["", "# Benchmarks", "",
                  "Measured by `fvkfem bench` (see each section for its command and machine "
                  "state); included here verbatim from validation/benchmarks/.", ""]
        for md in bench:
            text = md.read_text()
            # demote headings and make image links relative to the report
            text = "\n".join(("#" + ln if ln.startswith("#") else ln) for ln in text.splitlines())
            text = text.replace("](", f"]({md.parent.name}/").replace(f"]({md.parent.name}/http", "](http")
            lines += [text, ""]
    path.write_text("\n".join(lines) + "\n")


def run_validation(quick: bool = False, names: list[str] | None = None,
                   root: Path = VALIDATION_DIR, report: Path | None = None,
                   progress: Callable[[str], None] = print, fresh: bool = False
                   ) -> list[tuple[ValidationCase, CheckResult]]:
    """Run the registered cases (quick ones only with ``quick``) and write the report;
    ``fresh``: recompute every study run instead of reusing the cache.

    ``report``: the report path (default ``root/REPORT.md``); its JSON twin and the
    figures (``figures/`` next to the report) go beside it, so a report written elsewhere
    (CI, tests) leaves the committed ``validation/`` untouched.
    """
    t0, started = time.perf_counter(), utc_now()
    report = Path(report) if report is not None else root / "REPORT.md"
    report.parent.mkdir(parents=True, exist_ok=True)
    figdir = report.parent / "figures"
    figdir.mkdir(exist_ok=True)
    results = []
    for name in names or REGISTERED:
        case = load_case(name, root)
        if quick and not case.quick:
            continue
        progress(f"validate: {name} ...")
        res = run_case(case, quick, figdir, fresh=fresh)
        progress(f"validate: {name}: {'PASS' if res.passed else 'FAIL'} ({res.wall_time_s:.1f} s;"
                 f" {provenance_text(res.provenance)}) {res.summary}")
        results.append((case, res))
    wall = time.perf_counter() - t0
    selected = {c.name for c, _ in results}
    not_run = [n for n in REGISTERED if n not in selected and
               not (quick and not load_case(n, root).quick)] if names else []
    write_report(results, quick, report, wall, fresh=fresh, started=started,
                 not_run=not_run)
    write_json(report.with_suffix(".json"),
               {c.name: {"passed": r.passed, "summary": r.summary, "measured": r.measured,
                         "wall_time_s": r.wall_time_s, "provenance": r.provenance}
                for c, r in results})
    return results
