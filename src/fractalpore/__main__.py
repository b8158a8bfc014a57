"""``python -m fractalpore`` is the ``fractalpore`` command."""

import sys

from .cli import main

sys.exit(main())
