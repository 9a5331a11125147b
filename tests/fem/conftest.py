import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))


def pytest_collection_modifyitems(config, items):
    """@pytest.mark.slow tests of tests/fem and tests/numerics run only with -m slow."""
    if "slow" in (config.getoption("-m") or ""):
        return
    here = os.path.dirname(__file__)
    mine = (here, os.path.join(os.path.dirname(here), "numerics"))
    skip = pytest.mark.skip(reason="slow; run with -m slow")
    for item in items:
        if "slow" in item.keywords and str(item.fspath).startswith(mine):
            item.add_marker(skip)
