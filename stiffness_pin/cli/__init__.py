"""The ``stiffness-pin`` command line: :mod:`.app` is the entry point (parser, command discovery,
exit codes), :mod:`.commands` the subcommands, built on :mod:`.arguments` (option parsing),
:mod:`.output` (JSON, tables, atomic files) and :mod:`.progress`."""
