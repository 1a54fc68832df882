"""``stiffness-pin robots``: the built-in robots (name, dof, tip, source).

``--all`` lists every URDF example-robot-data ships instead, by its ``erd:`` name, with its root
link, candidate tips and movable joint count.
"""

from __future__ import annotations

import argparse

from ...errors import RobotModelError
from ..arguments import add_format_argument
from ..output import print_json

# The numerical modules are imported inside the functions that use them, for start-up
# time: registering the parser (stiffness-pin --help) imports no Pinocchio or scipy.

#: the width of the ``tips`` column of ``robots --all`` (the JSON lists every tip)
TIPS_WIDTH = 60


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "robots", help="list the built-in robots",
        description="List the built-in robots: name, degrees of freedom, tip frame, default task "
        "space, URDF source and a description. Any name can be passed as ROBOT to the other "
        "commands; so can a URDF path. With --all: every URDF example-robot-data ships, by its "
        "erd:<package>/<file> name (usable as ROBOT), with its root link, candidate tips and "
        "movable joint count.")
    p.add_argument("--all", action="store_true",
                   help="list every example-robot-data URDF (erd: names) instead of the catalog")
    add_format_argument(p)
    p.set_defaults(func=run)


def rows() -> list[dict]:
    from ...robot_catalog import catalog
    out = []
    for e in catalog():
        kind, _, rel = e.source.partition(":")
        out.append({"name": e.name, "dof": e.dof, "tip": e.tip, "space": e.space,
                    "locked": list(e.lock),
                    "source": ("example-robot-data" if kind == "erd" else "project") + ":" + rel,
                    "path": str(e.path()), "description": e.description})
    return out


def erd_rows() -> list[dict]:
    """One row per example-robot-data URDF: ``name``, ``joints``, ``root``, ``tip`` (the default
    tip of a chain, else ``None``), ``candidate_tips``, ``catalog``, ``source``, ``path`` and
    ``error`` (why the file is refused, else ``None``)."""
    from ...robot import load_tree
    from ...robot_catalog import erd_robots
    out = []
    for e in erd_robots():
        row = {"name": e.name, "joints": 0, "root": None, "tip": None, "candidate_tips": [],
               "catalog": e.catalog_name, "source": f"example-robot-data:{e.relative}",
               "path": str(e.path()), "error": None}
        try:
            tree = load_tree(e.name)
        except RobotModelError as exc:
            row["error"] = str(exc).removeprefix(str(e.path()) + ": ")
        else:
            row.update(joints=len(tree.movable_joints), root=tree.root,
                       tip=tree.tip, candidate_tips=[{"name": name, "movable_joints": n}
                                                     for name, n in tree.candidate_tips.items()])
        out.append(row)
    return out


def _tips_cell(row: dict) -> str:
    if row["error"]:
        return f"refused: {row['error']}"
    # the longest chains first (limbs before sensor frames); the JSON keeps the file's order
    ranked = sorted(row["candidate_tips"], key=lambda t: -t["movable_joints"])
    tips = [f"{t['name']} ({t['movable_joints']})" for t in ranked]
    if len(tips) == 1:
        return tips[0]
    text = f"{len(tips)}: " + ", ".join(tips)
    return text if len(text) <= TIPS_WIDTH else text[:TIPS_WIDTH - 1].rsplit(", ", 1)[0] + ", …"


def _print_table(data: list[dict], head: tuple[str, ...]) -> None:
    width = {h: max(len(h), *(len(str(r[h])) for r in data)) for h in head}
    print("  ".join(h.ljust(width[h]) for h in head).rstrip())
    for r in data:
        print("  ".join(str(r[h]).ljust(width[h]) for h in head).rstrip())


def run(args: argparse.Namespace) -> int:
    data = erd_rows() if args.all else rows()
    if args.format == "json":
        print_json({"robots": data})
        return 0
    if args.all:
        table = [{**r, "tips": _tips_cell(r), "catalog": r["catalog"] or "",
                  "root": r["root"] or "-"} for r in data]
        _print_table(table, ("name", "joints", "root", "catalog", "tips"))
        print("tips: candidate tips (leaf links) with the movable joints on their chains, longest "
              "first")
        print(f"{len(data)} URDF files; any name is a ROBOT; 'stiffness-pin info NAME' lists "
              "every tip")
        return 0
    _print_table(data, ("name", "dof", "tip", "space", "source"))
    return 0

