"""``python -m delvor``: the ``delvor`` command (see :mod:`delvor.cli`)."""

import sys

from .cli import main

sys.exit(main())
