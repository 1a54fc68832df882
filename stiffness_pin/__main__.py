"""``python -m stiffness_pin``: the same command line as ``stiffness-pin``
(:func:`stiffness_pin.cli.app.main`)."""

import sys

from .cli.app import main

sys.exit(main())
