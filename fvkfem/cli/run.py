"""``fvkfem run CASE.yaml [--out DIR]``: validate, mesh, solve, analyse, write.

Writes DIR/summary.json (contract keys, SI units, z up), fields.vtu (ParaView), pictures
(PNG), profiles (.npz), run.log and, for continuation runs, checkpoints/ (one per
converged step; ``--resume`` continues an interrupted run from the last one).

Exit status: 0 done; 2 invalid input (nothing computed); 3 numerical failure or a run that
would not fit (mesh, memory); 130 / 143 interrupted by SIGINT (Ctrl-C) / SIGTERM — the
summary then says ``status: interrupted`` with the signal and the last completed step,
and ``--resume`` continues from it.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from fvkfem.cli.execution import add_execution_options, sigterm_interrupts
from fvkfem.errors import InputError


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser("run", help="run a case", description=__doc__)
    p.add_argument("case", type=Path, help="case file (YAML)")
    p.add_argument("--out", type=Path, default=None,
                   help="output folder (default results/<case name>)")
    p.add_argument("--refinement", type=float, default=None,
                   help="override discretization.refinement (e.g. 0.5 for a quick look)")
    p.add_argument("--allow-coarse", action="store_true",
                   help="run even if the mesh is too coarse for the predicted wrinkles "
                        "(recorded in diagnostics; the wrinkle results are then untrustworthy)")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted continuation from its last checkpoint in "
                        "DIR/checkpoints (same case and mesh, else exit 2); without a "
                        "checkpoint the run starts from the beginning")
    p.add_argument("--max-memory", type=float, default=None, metavar="GB",
                   help="refuse (exit 3) a run predicted to need more memory than this "
                        "(default: 85 %% of what the machine has free)")
    p.add_argument("--quiet", action="store_true",
                   help="print nothing while running (run.log still gets every line)")
    g = p.add_argument_group("discretization.sector: preferred (a scan over sectors, as "
                             "fvkfem scan; the options below apply to it only)")
    add_execution_options(g)
    return p


def run(args: argparse.Namespace) -> int:
    from fvkfem.case.loader import load_case  # lazy: loaded when this command runs
    from fvkfem.cli.options import case_override, writable_folder  # lazy
    from fvkfem.pipeline import run as run_case  # lazy: loaded when this command runs

    # every argument is checked before the pipeline starts (exit 2, nothing written)
    case = load_case(args.case)
    if case.discretization.sector == "preferred":
        return _run_preferred(args, case.name)
    if args.refinement is not None:
        case_override("--refinement", "discretization.refinement", args.refinement)
    writable_folder(args.out if args.out is not None else Path("results") / case.name,
                    "--out")
    if args.max_memory is not None and not (args.max_memory > 0 and
                                            math.isfinite(args.max_memory)):
        raise InputError(f"--max-memory: got {args.max_memory}; allowed: a number of GB > 0",
                         path="--max-memory", value=args.max_memory, allowed="> 0 (GB)")
    with sigterm_interrupts():
        summary = run_case(args.case, args.out, verbose=not args.quiet,
                           refinement=args.refinement, allow_coarse=args.allow_coarse,
                           resume=args.resume,
                           max_memory=None if args.max_memory is None else
                           args.max_memory * 1e9)
    print(f"fvkfem: {summary['name']}: {summary['status']}, converged={summary['converged']}, "
          f"wall time {summary['wall_time_s']:.1f} s; summary in "
          f"{(args.out or Path('results') / summary['name']) / 'summary.json'}")
    return 0


def _run_preferred(args: argparse.Namespace, name: str) -> int:
    """``discretization.sector: preferred``: the scan of ``fvkfem scan`` into ``--out``
    (default results/<name>): summary.json with the scan keys and the state at N*."""
    from fvkfem.cli.scan import finish, scan_case  # lazy: loaded when this command runs

    if args.resume or args.max_memory is not None:
        opt = "--resume" if args.resume else "--max-memory"
        raise InputError(f"{opt}: not with discretization.sector: preferred (a scan resumes "
                         "from its cache by itself)", path=opt, value=True,
                         allowed="absent with sector: preferred")
    out = args.out if args.out is not None else Path("results") / name
    with sigterm_interrupts():
        summary = scan_case(args.case, out, args, quiet=args.quiet)
    n = summary["preferred_number"]
    print(f"fvkfem: {name}: scan {summary['status']}, preferred wrinkle number N* = "
          + (f"{n:.2f}" if n is not None else "none") + f" over {len(summary['scan'])} "
          f"sectors; summary in {out / 'summary.json'}, state at N* in {out / 'state'}")
    return finish(summary, str(out / "summary.json"))
