"""Run FvK runs of a validation case under the case's own cache keys, one process each.

    FVKFEM_CACHE=DIR OMP_NUM_THREADS=1 python3 validation/benchmarks/prerun.py CASE NAME...
    python3 validation/benchmarks/prerun.py CASE --list

CASE is ``drops_interaction`` or ``drops_two_tft``. Such a case runs its FvK runs one after
the other; started as separate processes (two at a time on the two cores, one thread each)
they share the machine, and ``fvkfem validate --case CASE`` then finds each in the cache
(the same case text, the same package source: the same key) and reuses it, naming its
commit and date in the report.
"""

from __future__ import annotations

import sys
from typing import Any, Callable

import yaml

from fvkfem.studies.runs import run_folder
from fvkfem.validation import checks_drops, checks_interaction
from fvkfem.validation.checks_wrinkles import _workdir
from fvkfem.validation.registry import load_case

#: validation case -> its FvK runs by name
RUNS: dict[str, Callable[[Any], dict[str, dict[str, Any]]]] = {
    "drops_interaction": checks_interaction.fvk_cases,
    "drops_two_tft": checks_drops.fvk_cases,
}


def main(argv: list[str]) -> None:
    if not argv or argv[0] not in RUNS:
        raise SystemExit(f"usage: prerun.py CASE NAME... | CASE --list (CASE: {', '.join(RUNS)})")
    case = load_case(argv[0])
    cases = RUNS[argv[0]](case)
    if argv[1:] in (["--list"], []):
        print(" ".join(cases))
        return
    for name in argv[1:]:
        if name not in cases:
            raise SystemExit(f"{name!r}: not a run of {argv[0]} ({', '.join(cases)})")
        s = run_folder(yaml.safe_dump(cases[name], sort_keys=False), _workdir(case) / name)
        print(f"{name}: {s.get('status')}, {s.get('dofs')} DOFs, "
              f"{(s.get('provenance') or {}).get('wall_s')} s")


if __name__ == "__main__":
    main(sys.argv[1:])
