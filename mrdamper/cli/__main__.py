"""``python -m mrdamper.cli``: the ``mrdamper`` command."""

import sys

from mrdamper.cli import main

sys.exit(main())
