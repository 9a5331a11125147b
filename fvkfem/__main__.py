import sys

from fvkfem.cli import main

sys.exit(main())
