"""``python -m hinf_tracking`` runs the ``hinf-tracking`` command."""

import sys

from .cli import main

sys.exit(main())
