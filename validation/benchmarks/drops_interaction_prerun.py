"""Run one FvK run of the validation case drops_interaction under the case's own cache key.

    FVKFEM_CACHE=DIR OMP_NUM_THREADS=1 python3 validation/benchmarks/drops_interaction_prerun.py NAME
    python3 validation/benchmarks/drops_interaction_prerun.py --list

The case runs its five FvK runs one after the other (about 3 h on one core). Started as
separate processes, one per run, they share the two cores; ``fvkfem validate --case
drops_interaction`` then finds each in the cache (the same case text, the same package
source: the same key) and reuses it, naming its commit and date in the report.
"""

from __future__ import annotations

import sys

import yaml

from fvkfem.studies.runs import run_folder
from fvkfem.validation.checks_interaction import fvk_cases
from fvkfem.validation.checks_wrinkles import _workdir
from fvkfem.validation.registry import load_case


def main() -> None:
    case = load_case("drops_interaction")
    cases = fvk_cases(case)
    if sys.argv[1:] in (["--list"], []):
        print(" ".join(cases))
        return
    for name in sys.argv[1:]:
        if name not in cases:
            raise SystemExit(f"{name!r}: not a run of drops_interaction ({', '.join(cases)})")
        s = run_folder(yaml.safe_dump(cases[name], sort_keys=False), _workdir(case) / name)
        print(f"{name}: {s.get('status')}, {s.get('dofs')} DOFs, "
              f"{(s.get('provenance') or {}).get('wall_s')} s")


if __name__ == "__main__":
    main()
