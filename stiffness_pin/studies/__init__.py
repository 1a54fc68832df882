"""The papers' studies: the closed paths of Figs. 5 and 7, the Stewart–Gough platform, PROMPT.

Modules: :mod:`.closed_paths` (Sec. VI, Figs. 5 and 7; re-exported here), :mod:`.stewart` (the
platform of Sec. VI-B), :mod:`.prompt` (the PROMPT paper's procedure and its comparison, with
:mod:`.primer`, the HPV theorem; the link stiffness P(1) is in
:mod:`stiffness_pin.flexible.sections`, also reachable here as ``studies.sections``),
:mod:`.tables` (Tables IV–V) and :mod:`.example_fields` (the control fields of Sec. VII-B).
"""

from ..flexible import sections
from . import example_fields, primer, prompt, stewart, tables
from .closed_paths import (
    FIG5_CASES,
    PAPER_STEPS,
    TWO_LINK_C,
    TWO_LINK_CENTER,
    TWO_LINK_K,
    TWO_LINK_RADIUS,
    TWO_LINK_TAU0,
    TWO_LINK_XI0,
    Case,
    fig5_study,
    fig7_study,
    stewart_loop,
    two_link_loop,
    two_link_path,
    two_link_robot,
)

__all__ = [
    "Case",
    "example_fields",
    "tables",
    "FIG5_CASES",
    "PAPER_STEPS",
    "TWO_LINK_C",
    "TWO_LINK_CENTER",
    "TWO_LINK_K",
    "TWO_LINK_RADIUS",
    "TWO_LINK_TAU0",
    "TWO_LINK_XI0",
    "fig5_study",
    "fig7_study",
    "primer",
    "prompt",
    "sections",
    "stewart",
    "stewart_loop",
    "two_link_loop",
    "two_link_path",
    "two_link_robot",
]
