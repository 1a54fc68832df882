"""Flexible links, passive joints and link weights: the virtual-joint family (Table III rows 2, 5
and 6, Appendix F (129)–(147); row 4 (128) for the Stewart–Gough platform is in
:mod:`stiffness_pin.studies.stewart`).

Modules: :mod:`.sections` (materials and cross-sections, the link stiffness P(1) of the PROMPT
paper), :mod:`.beams` (:class:`Beam`, the Euler–Bernoulli 6×6 link stiffness),
:mod:`.virtual_joints` (the augmented Pinocchio model with ``PX, PY, PZ, RX, RY, RZ`` springs at
each flexible link's distal end), :mod:`.vjm` (:func:`vjm_stiffness`, (145)/(142)/(147)) and
:mod:`.equilibrium` (:func:`static_equilibrium`, the loaded elastostatic equilibrium and its
tangent stiffness).
"""

from .beams import Beam, shear_modulus
from .equilibrium import Equilibrium, static_equilibrium, tip_displacement
from .sections import (
    MATERIALS,
    Material,
    Section,
    hollow_circular_section,
    link_stiffness,
    material,
    parse_section,
    rectangular_section,
    solid_circular_section,
    youngs_modulus,
)
from .virtual_joints import VIRTUAL_AXES, FlexibleArm, FlexibleLink, chain_links, flexible_arm
from .vjm import VJMResult, vjm_stiffness, vjm_stiffness_batch, zero_stiffness_directions

__all__ = [
    "MATERIALS", "VIRTUAL_AXES", "Beam", "Equilibrium", "FlexibleArm", "FlexibleLink",
    "Material", "Section", "VJMResult", "chain_links", "flexible_arm", "hollow_circular_section",
    "link_stiffness", "material", "parse_section", "rectangular_section", "shear_modulus",
    "solid_circular_section", "static_equilibrium", "tip_displacement", "vjm_stiffness",
    "vjm_stiffness_batch", "youngs_modulus", "zero_stiffness_directions",
]
