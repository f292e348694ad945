"""``python -m isolab``: the same as the ``isolab`` command."""

import sys

from .cli import main

sys.exit(main())
