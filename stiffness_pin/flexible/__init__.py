"""Flexible links, passive joints and link weights: [G] Table III rows 2, 4, 5 and 6 ([G]
Appendix F, (121)–(147)).

Modules: :mod:`.sections` (materials and cross-sections, the link stiffness [P] (1)),
:mod:`.beams` (:class:`Beam`, the Euler–Bernoulli 6×6 link stiffness), :mod:`.vjm`
(:func:`vjm_stiffness`, [G] (145)/(142)/(147), and its batch) and :mod:`.parallel` (row 4,
[G] (128): the elastic passive joints of a parallel robot), :mod:`.link_model`
(:func:`link_model`, the springs as the commands echo them: lengths, sections, moduli, the mass
carried, the compliances). The augmented Pinocchio model with
``PX, PY, PZ, RX, RY, RZ`` springs at each flexible link's distal end and the loaded equilibrium
on it are core (:mod:`stiffness_pin.equilibrium`, :func:`stiffness_pin.static_equilibrium`): the
core solves the equilibrium of any arm, this family supplies the link physics.
"""

from .beams import MIN_LENGTH, Beam, shear_modulus
from .link_model import LinkModelRow, link_model
from .parallel import elastic_passive_stiffness, passive_joint_coordinates, passive_joint_stiffness
from .sections import (
    LENGTH_UNITS,
    MATERIALS,
    MODULUS_RANGE,
    SIZE_RANGE,
    Material,
    Section,
    check_modulus,
    hollow_circular_section,
    link_stiffness,
    material,
    parse_section,
    rectangular_section,
    solid_circular_section,
    split_length_unit,
    youngs_modulus,
)
from .vjm import (
    ZERO_STIFFNESS_RTOL,
    VJMResult,
    vjm_stiffness,
    vjm_stiffness_batch,
    zero_stiffness_directions,
)

__all__ = [
    "LENGTH_UNITS", "MATERIALS", "MIN_LENGTH", "MODULUS_RANGE", "SIZE_RANGE",
    "ZERO_STIFFNESS_RTOL", "Beam", "LinkModelRow", "Material", "Section", "VJMResult",
    "check_modulus", "elastic_passive_stiffness", "hollow_circular_section", "link_model",
    "link_stiffness", "material", "parse_section", "passive_joint_coordinates",
    "passive_joint_stiffness", "rectangular_section", "shear_modulus", "solid_circular_section",
    "split_length_unit", "vjm_stiffness", "vjm_stiffness_batch", "youngs_modulus",
    "zero_stiffness_directions",
]
