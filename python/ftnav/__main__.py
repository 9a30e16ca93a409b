"""``python -m ftnav``: the ``ftnav`` command."""

import sys

from .cli import main

sys.exit(main())
