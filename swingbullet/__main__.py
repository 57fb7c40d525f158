"""``python -m swingbullet``: the same as the ``swingbullet`` command."""

import sys

from .cli import main

sys.exit(main())
