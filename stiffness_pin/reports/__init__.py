"""Reports: what a command prints, computed by the library from the families' results.

The command line parses and formats; the numbers of its reports come from here. Like the
studies, a report may use every family (the virtual-joint stiffness of ``flexible`` when links,
passive joints or weights are given).

- :mod:`.analyze`: the ``analyze`` report (Table II of [G] at one configuration).
"""
