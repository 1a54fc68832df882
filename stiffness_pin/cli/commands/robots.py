"""``stiffness-pin robots``: the built-in robots (name, dof, tip, source)."""

from __future__ import annotations

import argparse

from ...robot_catalog import catalog
from ..arguments import add_format_argument
from ..output import print_json


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "robots", help="list the built-in robots",
        description="List the built-in robots: name, degrees of freedom, tip frame, default task "
        "space, URDF source and a description. Any name can be passed as ROBOT to the other "
        "commands; so can a URDF path.")
    add_format_argument(p)
    p.set_defaults(func=run)


def rows() -> list[dict]:
    out = []
    for e in catalog():
        kind, _, rel = e.source.partition(":")
        out.append({"name": e.name, "dof": e.dof, "tip": e.tip, "space": e.space,
                    "locked": list(e.lock),
                    "source": ("example-robot-data" if kind == "erd" else "project") + ":" + rel,
                    "path": str(e.path()), "description": e.description})
    return out


def run(args: argparse.Namespace) -> int:
    data = rows()
    if args.format == "json":
        print_json({"robots": data})
        return 0
    head = ("name", "dof", "tip", "space", "source")
    width = {h: max(len(h), *(len(str(r[h])) for r in data)) for h in head}
    print("  ".join(h.ljust(width[h]) for h in head).rstrip())
    for r in data:
        print("  ".join(str(r[h]).ljust(width[h]) for h in head).rstrip())
    return 0
