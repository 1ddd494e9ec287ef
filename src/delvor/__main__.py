"""``python -m delvor``: the ``delvor`` command (see :mod:`delvor.cli`)."""

import sys

from .cli import main

# guarded: a process that imports this module (multiprocessing's spawn does, for the main module of the
# process it starts workers for) does not run the command
if __name__ == "__main__":
    sys.exit(main())
