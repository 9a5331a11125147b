"""``fvkfem scan CASE.yaml [--out DIR] [--json]``: the preferred wrinkle number N*.

For a centred drop or an annulus: the wrinkling energy ΔE(m) per full sheet on cyclic
sectors of 360°/m, each reached by continuation in bendability from below the onset,
bracketed over m and refined by a parabola in ln m (fvkfem.studies.scan). Writes
DIR/summary.json (``preferred_number``, ``scan``, ``bracketed``, ``path_followed``,
``refinement_check`` when asked, and the run keys of the state at N*),
DIR/delta_energy.png, DIR/points/m###/ (one run folder per m) and DIR/state/ (the run at
m = round(N*)). Runs are cached by the content hash of their case and of the package
source: a scan run again reuses every finished run (``--fresh`` recomputes).

The runs execute on a dask LocalCluster on this machine (``--workers``; workers × threads
≤ cores), on an existing dask scheduler (``--scheduler ADDRESS``) or in this process
(``--serial``). Exit status: 0 done (N* found, or no wrinkles: the summary says why);
2 invalid input; 3 the minimum was not bracketed or the onset plan failed (the summary
says why); 130 / 143 interrupted (run it again to resume from the cache).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from fvkfem.cli.execution import (add_execution_options, check_execution_options,
                                  sigterm_interrupts)


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser("scan", help="preferred wrinkle number N* over sector wavenumbers",
                       description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("case", type=Path, help="case file (YAML): one centred drop, or an annulus")
    p.add_argument("--out", type=Path, default=None,
                   help="output folder (default results/<case name>_scan)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    add_execution_options(p)
    p.add_argument("--refinement-check", type=float, nargs="?", const=1.4, default=None,
                   metavar="FACTOR", help="also bracket N* on meshes FACTOR times finer "
                                          "(default 1.4)")
    p.add_argument("--m0", type=int, default=None,
                   help="first sector wavenumber (default: the critical m at the onset x "
                        "(eps^-1 / onset)^(1/4), at most the critical m at eps^-1)")
    p.add_argument("--max-points", type=int, default=9,
                   help="most sector wavenumbers on the bracketing chain (default 9)")
    p.add_argument("--refinement", type=float, default=None,
                   help="override discretization.refinement")
    p.add_argument("--allow-coarse", action="store_true",
                   help="run sectors whose mesh is too coarse for the predicted wrinkles")
    return p


def scan_case(case_path: Path, out: Path | None, args: argparse.Namespace, *,
              quiet: bool = False) -> dict[str, Any]:
    """Validate, then run the scan of ``case_path`` (``fvkfem scan`` and ``fvkfem run`` on
    ``discretization.sector: preferred``); returns the summary."""
    from fvkfem.case.loader import load_case, parse_yaml  # lazy: loaded when this command runs
    from fvkfem.cli.options import case_override, writable_folder  # lazy
    from fvkfem.errors import InputError  # lazy: loaded when this command runs
    from fvkfem.studies.executor import make_executor  # lazy: loaded when this command runs
    from fvkfem.studies.onset import scan_case_problems  # lazy
    from fvkfem.studies.scan import ScanOptions, run_scan  # lazy

    case = load_case(case_path)                     # exit 2 before anything runs
    data = parse_yaml(Path(case_path).read_text(encoding="utf-8"), str(case_path))
    scan_case_problems(data)
    refinement = getattr(args, "refinement", None)
    if refinement is not None:
        case_override("--refinement", "discretization.refinement", refinement)
        data.setdefault("discretization", {})["refinement"] = refinement
    check_execution_options(args)
    f = getattr(args, "refinement_check", None)
    if f is not None and not 1.0 < f <= 4.0:
        raise InputError(f"--refinement-check: got {f}; allowed: a factor 1 < FACTOR <= 4",
                         path="--refinement-check", value=f, allowed="1 < FACTOR <= 4")
    m0, mp = getattr(args, "m0", None), getattr(args, "max_points", 9)
    if m0 is not None and not 3 <= m0 <= 2000:
        raise InputError(f"--m0: got {m0}; allowed: 3 <= m0 <= 2000", path="--m0",
                         value=m0, allowed="3 <= m0 <= 2000")
    if not 3 <= mp <= 40:
        raise InputError(f"--max-points: got {mp}; allowed: 3 <= N <= 40",
                         path="--max-points", value=mp, allowed="3 <= N <= 40")
    out = Path(out) if out is not None else Path("results") / f"{case.name}_scan"
    writable_folder(out, "--out")
    opts = ScanOptions(m0=m0, max_points=mp, refinement_check=f,
                       allow_coarse=bool(getattr(args, "allow_coarse", False)),
                       fresh=bool(args.fresh))
    log = (lambda s: None) if quiet else (lambda s: print(s, flush=True))
    ex = make_executor(serial=args.serial, address=args.scheduler, workers=args.workers)
    try:
        log(f"fvkfem scan: {case.name}: runs on {ex.describe()}")
        dash = getattr(ex, "dashboard", None)
        if dash:
            log(f"fvkfem scan: dask dashboard at {dash}")
        return run_scan(data, out, ex, opts, log=log)
    finally:
        ex.close()


def finish(summary: dict[str, Any], out_hint: str) -> int:
    """Exit status of a scan (module docstring); the failure text goes to stderr."""
    from fvkfem.errors import NumericalError  # lazy: loaded when this command runs

    if summary["status"] != "ok":
        raise NumericalError(f"scan {summary.get('name')}: {summary.get('reason')} "
                             f"(summary in {out_hint})")
    if summary["plan"] and summary["plan"].get("wrinkled") and not summary["bracketed"]:
        raise NumericalError(f"scan {summary.get('name')}: "
                             + "; ".join(summary["diagnostics"]) + f" (summary in {out_hint})")
    return 0


def run(args: argparse.Namespace) -> int:

    with sigterm_interrupts():
        summary = scan_case(args.case, args.out, args, quiet=args.json)
    out = args.out if args.out is not None else Path("results") / f"{summary['name']}_scan"
    if args.json:
        from fvkfem.io.results import jsonable  # lazy: loaded when this command runs

        print(json.dumps(jsonable(summary)))
    else:
        n = summary["preferred_number"]
        pf = (summary.get("path_followed") or {})
        print(f"fvkfem scan: {summary['name']}: preferred wrinkle number N* = "
              + (f"{n:.2f}" if n is not None else "none")
              + f" (lowest energy on the bracketing chain at m = {summary['m_best']}"
              + (f", state at m = {st['m']}" if (st := summary.get("state")) else "")
              + f"; {len(summary['scan'])} sectors, bracketed={summary['bracketed']})"
              + (f"; path-followed number {pf.get('number')} (onset m = {pf.get('sector_m')})"
                 if pf else "") + f"; summary in {out / 'summary.json'}")
        rc = summary.get("refinement_check")
        if rc:
            print(f"fvkfem scan: refinement x{rc['factor']:g}: N* = {rc['preferred_number']}"
                  f" (difference {rc['difference']})")
    return finish(summary, str(out / "summary.json"))
