"""The link-model echo of ``analyze``, ``sag`` and ``map``: what the ``--links`` file became
(:func:`stiffness_pin.flexible.link_model`), as a table with units in its headers and as the
JSON key ``link_model`` (a list of objects; ``null`` without ``--links``).

Segment lengths, sections, ``E`` and ``G``, the mass each spring carries and the six diagonal
compliances of each segment: a unit slip or a tool offset that became beam is seen here.
"""

from __future__ import annotations

import argparse

from .links import FlexibleOptions, flexible_options

#: the compliance columns of the table: beam axes (x along the segment) or PX..RZ of a matrix
_COLUMNS = (("c_x", "m/N"), ("c_y", "m/N"), ("c_z", "m/N"), ("c_θx", "rad/N·m"),
            ("c_θy", "rad/N·m"), ("c_θz", "rad/N·m"))


def link_model_json(robot, options: FlexibleOptions | None) -> list[dict] | None:
    """The ``link_model`` of the JSON outputs: one object per flexible spring
    (:meth:`~stiffness_pin.flexible.link_model.LinkModelRow.summary`), ``None`` without links."""
    from ..flexible.link_model import link_model
    if options is None or not options.links:
        return None
    rows = link_model(robot, links=options.links, passive=options.passive)
    return [row.summary() for row in rows]


def link_model_of_args(args: argparse.Namespace, robot) -> list[dict] | None:
    """:func:`link_model_json` of the ``--links``/``--passive`` options of ``args``."""
    if args.links is None:
        return None
    return link_model_json(robot, flexible_options(args, robot))


def print_link_model(rows: list[dict] | None, indent: str = "") -> None:
    """The table of ``rows`` (:func:`link_model_json`); nothing when ``None``."""
    if rows is None:
        return
    print(f"{indent}link model   {len(rows)} flexible spring(s) (ℓ the segment; carried: the "
          "mass beyond the spring; diagonal compliances in the beam axes, x along the segment, "
          "or PX..RZ of a 6x6 matrix):")
    name = max([len("link")] + [len(r["link"]) for r in rows])
    section = max([len("section")] + [len(r["section"]) for r in rows])
    head = (f"{indent}  {'link':<{name}} {'role':<4} {'ℓ (m)':>8} {'section':<{section}} "
            f"{'E (Pa)':>9} {'G (Pa)':>9} {'carried (kg)':>12}")
    head += "".join(f" {f'{c} ({u})':>14}" for c, u in _COLUMNS)
    print(head)
    for r in rows:
        E = "-" if r["E"] is None else f"{r['E']:.4g}"
        G = "-" if r["G"] is None else f"{r['G']:.4g}"
        line = (f"{indent}  {r['link']:<{name}} {r['role']:<4} {r['length']:>8.5g} "
                f"{r['section']:<{section}} {E:>9} {G:>9} {r['mass_carried']:>12.5g}")
        line += "".join(f" {c:>14.4g}" for c in r["compliances"])
        print(line)
