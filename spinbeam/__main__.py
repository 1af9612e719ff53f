"""``python -m spinbeam`` is the ``spinbeam`` command."""

import sys

from spinbeam.cli import main

sys.exit(main())
