"""The ``stiffness-pin`` command line: :mod:`.app` is the entry point, :mod:`.commands` the
subcommands."""
