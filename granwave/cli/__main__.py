"""``python -m granwave.cli``: the same as the ``granwave`` command."""

import sys

from . import main

sys.exit(main())
