"""``python -m lspi``: the ``lspi`` command (studies of section 4, figures); see :mod:`lspi.studies.cli`."""

import sys

from .studies.cli import main

if __name__ == "__main__":
    sys.exit(main())
