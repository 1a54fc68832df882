"""CLI subcommands: each module here defines ``register(subparsers)``; see :mod:`stiffness_pin.cli`."""
