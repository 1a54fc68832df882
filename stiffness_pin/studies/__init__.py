"""The papers' studies: the closed paths of Figs. 5 and 7, the Stewart–Gough platform, PROMPT."""

from . import prompt, stewart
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
    "prompt",
    "stewart",
    "stewart_loop",
    "two_link_loop",
    "two_link_path",
    "two_link_robot",
]
