"""``python -m finite_time_ctrl`` runs the ``ftc`` command line."""

import sys

from .cli import main

sys.exit(main())
