"""``python -m getup``: the ``getup`` command line (as the console script)."""

import sys

from getup.cli import main

sys.exit(main())
