"""``--links FILE``, ``--passive JOINT,…`` and ``--gravity``: the virtual-joint options shared by
``analyze``, ``map`` and ``sag`` ([G] Table III rows 2, 5, 6; :mod:`stiffness_pin.flexible`).

``--links`` is a JSON object, link name → one of::

    {"section": "hollow:0.06,0.05", "material": "aluminium"}           # E, G of the material
    {"section": "rect:0.04,0.02", "E": 200e9, "G": 79.3e9, "height_axis": [0, 0, 1]}
    [[...6 numbers...], ... 6 rows]                                    # 6×6 stiffness, PX..RZ

(sections ``solid:D``, ``hollow:D,d``, ``rect:H,W`` in metres, or with a unit on each size,
``hollow:60mm,50mm``, ``6cm``, ``0.06m``; a size outside 1 mm..2 m is refused, suggesting the
metre value; ``height_axis`` is the direction of
the section's height in the frame of the link's joint, required for a rectangle). Two names are
not links (:mod:`stiffness_pin.equilibrium`): ``"*"`` gives its value to every link on the chain
with a nonzero segment (named links override it; the zero-length ones stay rigid, listed in one
line ``rigid (zero-length segment): …`` and in the JSON ``zero_length``), and ``"tool"`` makes
the ``--tcp`` offset a spring from the URDF tip frame to the tool point (without it the offset
is rigid: the JSON ``tool`` is ``"rigid"``, ``"flexible"``, or ``null`` without ``--tcp``).
"""

from __future__ import annotations

import argparse
import functools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InvalidInputError
from .arguments import NON_FINITE, check_tiny, number_list, parse_number, read_input_file, shown
from .errors import UsageError
from .output import format_matrix, format_vector

# The numerical modules are imported inside the functions that use them, for start-up
# time: registering the parser (stiffness-pin --help) imports no Pinocchio or scipy.
if TYPE_CHECKING:
    from ..flexible import Beam

_BEAM_KEYS = {"section", "material", "E", "G", "height_axis"}


@dataclass(frozen=True)
class FlexibleOptions:
    """The parsed options: ``links`` (name → Beam or 6×6, as in the file: ``"*"`` and
    ``"tool"`` included), ``passive`` names, ``gravity``, the file they came from
    (``source``), and what the robot made of them: ``springs`` (the flexible links, the
    wildcard resolved, ``"tool"`` when the tool is flexible), ``tool`` (``"rigid"``,
    ``"flexible"``, ``None`` without a tool offset) and ``zero_length`` (the links the
    wildcard left rigid)."""

    links: dict
    passive: tuple[str, ...]
    gravity: bool
    source: str | None = None
    springs: tuple[str, ...] = ()
    tool: str | None = None
    zero_length: tuple[str, ...] = ()

    def describe(self) -> dict:
        """The JSON ``flexible`` object of ``analyze`` and ``map``."""
        return {"links_file": self.source, "links": sorted(self.springs),
                "tool": self.tool, "zero_length": list(self.zero_length),
                "passive": list(self.passive), "gravity": self.gravity}


def add_flexible_arguments(parser: argparse.ArgumentParser) -> None:
    """``--links FILE``, ``--passive JOINT,…``, ``--gravity``."""
    g = parser.add_argument_group("flexible links, passive joints, link weights (Table III)")
    g.add_argument("--links", metavar="FILE",
                   help="JSON file: link name -> {\"section\": \"hollow:D,d\" (m, or "
                   "\"hollow:60mm,50mm\"; sizes 1 mm..2 m), \"material\": "
                   "\"aluminium\"} or {\"section\": …, \"E\": Pa, \"G\": Pa[, \"height_axis\": "
                   "[x,y,z]]} or a 6x6 stiffness (virtual coordinates PX,PY,PZ,RX,RY,RZ at the "
                   "link's distal joint); \"*\": every link on the chain with a nonzero segment "
                   "(named links override it, zero-length ones stay rigid); \"tool\": the --tcp "
                   "offset as a spring (rigid without it). A link's mass is split across its "
                   "spring (its own weight bends its beam)")
    g.add_argument("--passive", metavar="JOINT,...",
                   help="joints without stiffness (comma-separated names)")
    g.add_argument("--gravity", action="store_true",
                   help="count the link weights (URDF inertias, gravity -9.81 z)")


def _beam(name: str, spec: dict, option: str) -> Beam:
    from ..flexible import Beam, parse_section
    from ..flexible.beams import shear_modulus
    from ..flexible.sections import SIZE_RANGE, check_modulus, youngs_modulus
    unknown = set(spec) - _BEAM_KEYS
    if unknown:
        raise UsageError(f"{option}: link {shown(name)}: unknown key(s) "
                         f"{', '.join(sorted(map(str, unknown)))} (use section, material or E "
                         "and G, height_axis)")
    if "section" not in spec:
        raise UsageError(f"{option}: link {shown(name)}: needs \"section\" (e.g. "
                         "\"hollow:0.06,0.05\") or a 6x6 matrix")
    if ("material" in spec) == ("E" in spec):
        raise UsageError(f"{option}: link {shown(name)}: give either \"material\" or \"E\" "
                         "(and \"G\")")
    where = f"{option}: link {shown(name)}"
    _section_numbers(spec["section"], f"{where}: section")
    for key in ("E", "G"):
        _modulus_text(spec.get(key), f"{where}: {key}")
    try:
        section = parse_section(spec["section"], size_range=SIZE_RANGE)  # a unit slip: refused
        E = spec.get("material", spec.get("E"))
        E = youngs_modulus(E if isinstance(E, str) else float(E))
        G = shear_modulus(spec.get("G"), spec.get("material"))
        check_modulus("E", E), check_modulus("G", G)  # GPa typed for Pa: refused
        return Beam(section, E, G, height_axis=spec.get("height_axis"))
    except (InvalidInputError, TypeError, ValueError) as exc:
        raise UsageError(f"{option}: link {shown(name)}: {exc}") from None


def _section_numbers(section, where: str) -> None:
    """The numbers of a ``"section"`` string follow the command line's grammar (no ``1_0``),
    each with an optional length unit (``60mm``: :func:`stiffness_pin.flexible.sections.
    split_length_unit`)."""
    from ..flexible.sections import split_length_unit
    if not isinstance(section, str):
        return  # parse_section says what a section must be
    _, colon, rest = section.partition(":")
    if colon and rest.strip():
        try:
            number_list(",".join(split_length_unit(x)[0] for x in rest.split(",")), where)
        except UsageError as exc:
            if "expected comma-separated numbers" not in str(exc):
                raise  # not finite, or a denormal: number_list's own words
            raise UsageError(f"{where}: expected comma-separated numbers (m, or with a unit "
                             f"mm, cm, m), got {shown(rest)}") from None


def _modulus_text(value, where: str) -> None:
    """``E``/``G`` written as a string: a material name, or a number of the grammar; a JSON
    number: not below the smallest accepted magnitude."""
    if isinstance(value, str):
        if NON_FINITE.fullmatch(value.strip()) or any(c.isdigit() for c in value):
            parse_number(value, where)  # a number: the grammar's (raises its message)
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        check_tiny(value, where, value)


def read_links_file(path: str, option: str = "--links") -> dict:
    """The ``links`` mapping of a ``--links`` JSON file (module docstring); usage errors name
    the file and the link; a key given twice (a link, or a key of a link's object) is refused
    naming it."""
    text = read_input_file(Path(path), option)

    def unique_keys(pairs: list) -> dict:
        # object_pairs_hook: a key given twice is refused (else the last would win unseen)
        seen: dict = {}
        for key, value in pairs:
            if key in seen:
                raise UsageError(f"{option}: {shown(path, 120)}: key {shown(key)} is given "
                                 "twice (a JSON object takes each key once)")
            seen[key] = value
        return seen

    try:
        data = json.loads(text, object_pairs_hook=unique_keys)
    except RecursionError:
        raise UsageError(f"{option}: {shown(path, 120)} is nested too deeply") from None
    except json.JSONDecodeError as exc:
        raise UsageError(f"{option}: {shown(path, 120)} is not JSON ({exc.msg}, line "
                         f"{exc.lineno})") from None
    if not isinstance(data, dict) or not data:
        raise UsageError(f"{option}: {shown(path, 120)} must hold a non-empty JSON object "
                         "link name -> beam or 6x6 matrix")
    links = {}
    for name, spec in data.items():
        if isinstance(spec, dict):
            links[name] = _beam(name, spec, option)
        elif isinstance(spec, list):
            try:
                K = np.array(spec, dtype=float)
            except (TypeError, ValueError):
                K = None
            if K is None or K.shape != (6, 6) or not np.all(np.isfinite(K)):
                raise UsageError(f"{option}: link {shown(name)}: a matrix must be 6x6 of "
                                 "finite numbers")
            nonzero = np.abs(K[K != 0])
            if nonzero.size:
                check_tiny(K, f"{option}: link {shown(name)}", f"{nonzero.min():g}")
            links[name] = K
        else:
            raise UsageError(f"{option}: link {shown(name)}: expected an object (a beam) or a "
                             "6x6 matrix")
    return links


def flexible_options(args: argparse.Namespace, robot) -> FlexibleOptions | None:
    """The options of ``args`` checked against ``robot`` (names, segments, matrices), or
    ``None`` when none of ``--links``, ``--passive``, ``--gravity`` is given."""
    if args.links is None and args.passive is None and not args.gravity:
        return None
    from ..equilibrium import flexible_arm
    links = {} if args.links is None else read_links_file(args.links)
    passive = () if args.passive is None else tuple(
        n.strip() for n in args.passive.split(",") if n.strip())
    if args.passive is not None and not passive:
        raise UsageError("--passive: give joint names, comma-separated")
    try:
        arm = flexible_arm(robot, links, passive)  # names, chain, segments, matrices: checked
    except InvalidInputError as exc:
        option = "--passive" if str(exc).startswith("passive") else "--links"
        text = str(exc).removeprefix(f"{option[2:]}: ")  # the API's parameter name: the option's
        raise UsageError(f"{option}: {text}") from None
    return FlexibleOptions(links, passive, bool(args.gravity), args.links,
                           springs=tuple(lk.name for lk in arm.links), tool=arm.tool,
                           zero_length=arm.zero_length)


def flexible_notes(description: dict) -> list[str]:
    """The table lines that say how the tool offset and the zero-length links are modelled,
    from a dict with the keys ``tool`` and ``zero_length`` (:meth:`FlexibleOptions.describe`,
    ``Equilibrium.summary()``, ``VJMResult.summary()``); none when there is nothing to say
    (no tool offset, no link left rigid by the wildcard)."""
    lines = []
    tool = description.get("tool")
    if tool == "rigid":
        lines.append("tool offset  rigid (the last link's beam ends at the URDF tip frame; a "
                     "\"tool\" entry in --links makes the offset a spring)")
    elif tool == "flexible":
        lines.append("tool offset  flexible (the \"tool\" entry of --links: a spring from the "
                     "URDF tip frame to the tool point)")
    zero = description.get("zero_length") or ()
    if zero:
        lines.append(f"rigid (zero-length segment): {', '.join(zero)}")
    return lines


def print_flexible(res: dict, flexible: dict | None = None) -> None:
    """The table lines of a virtual-joint result that the mapping table does not show;
    ``flexible`` (:meth:`FlexibleOptions.describe`) adds :func:`flexible_notes`."""
    links = ", ".join(res["links"]) or "none (rigid)"
    weights = "on" if res["gravity"] else "off"
    print(f"virtual joints {res['equation']}: flexible links {links}; passive "
          f"{', '.join(res['passive']) or 'none'}; link weights {weights}")
    for line in flexible_notes(res if flexible is None else flexible):
        print(line)
    Z = np.asarray(res["zero_stiffness_directions"])
    if Z.size:
        print(f"zero stiffness along {Z.shape[1]} direction(s) (twists the passive joints leave "
              "free; no finite compliance, no deflection):")
        for i in range(Z.shape[1]):
            print("  " + format_vector(Z[:, i], ".4f"))
        K = np.asarray(res["K"])
        print("K_C (singular):")
        print(format_matrix(K, zero_below=1e-12 * float(np.abs(K).max())))
        print(f"condition number of J (augmented): {res['condition_number']:.4g}")


def map_flexible(args: argparse.Namespace, robot) -> tuple[bool, object, dict | None]:
    """``map``'s ``(gravity, evaluator, flexible)``: ``--gravity`` alone runs the batched CCT
    with the link weights; ``--links``/``--passive`` sweep the virtual-joint stiffness
    (:func:`stiffness_pin.flexible.vjm.vjm_stiffness_batch`, one configuration at a time, about
    4× the CCT's time per configuration); ``flexible`` is the JSON description (or ``None``)."""
    from ..flexible.vjm import vjm_stiffness_batch
    if args.gravity and args.mapping != "cct":
        raise UsageError("--gravity needs --mapping cct (the link weights are a load term)")
    options = flexible_options(args, robot)
    if options is None:
        return False, None, None
    if args.links is None and args.passive is None:
        return True, None, options.describe()
    if args.mapping != "cct":
        raise UsageError("--links and --passive give the virtual-joint stiffness (Table III), "
                         "a load mapping: use them with --mapping cct (default)")
    evaluator = functools.partial(vjm_stiffness_batch, links=options.links,
                                  passive=options.passive)
    return options.gravity, evaluator, options.describe()
