"""``python -m getup.cli``: the ``getup`` command line."""

import sys

from getup.cli import main

sys.exit(main())
