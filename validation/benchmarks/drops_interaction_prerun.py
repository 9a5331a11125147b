"""``prerun.py drops_interaction NAME...`` under its earlier name (drops_interaction.md)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from prerun import main  # noqa: E402

if __name__ == "__main__":
    main(["drops_interaction", *sys.argv[1:]])
