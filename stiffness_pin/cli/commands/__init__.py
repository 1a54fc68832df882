"""CLI subcommands: each module defines ``register(subparsers)``.

See :mod:`stiffness_pin.cli`; modules here are discovered, so a new command is a new file.
"""
