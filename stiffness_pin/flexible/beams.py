"""Euler–Bernoulli beam links: the 6×6 stiffness of a flexible link's virtual spring ([G] Table III
rows 2, 5, 6; [G] Appendix F).

A segment of length ``ℓ`` along its local x axis, clamped at its proximal end and loaded at its
distal end, without shear (Euler–Bernoulli), has the tip compliance (``[v; ω]`` order, wrench
``[f; m]`` at the tip, beam axes; ``i_y = ∫ y² dA`` resists δy and ``i_z = ∫ z² dA`` resists δz,
as in :class:`~stiffness_pin.flexible.sections.Section`)::

    δx  = ℓ/(EA) f_x                         θx = ℓ/(GJ) m_x
    δy  = ℓ³/(3E i_y) f_y + ℓ²/(2E i_y) m_z   θz = ℓ²/(2E i_y) f_y + ℓ/(E i_y) m_z
    δz  = ℓ³/(3E i_z) f_z − ℓ²/(2E i_z) m_y   θy = −ℓ²/(2E i_z) f_z + ℓ/(E i_z) m_y

(the cantilever terms ``ℓ³/3EI``, ``ℓ²/2EI``, ``ℓ/EI``; axial ``EA/ℓ`` and torsion ``GJ/ℓ``).
The stiffness is its inverse, rotated into the axes of the virtual spring (the distal joint's
origin frame, :mod:`stiffness_pin.equilibrium`): ``K = B K_beam Bᵀ``, ``B = diag(R, R)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..equilibrium import MIN_LENGTH
from ..errors import InvalidInputError
from ..quantities import symmetric_part
from ..validation import as_vector, real_scalar
from .sections import Material, Section, material, youngs_modulus


def _as_material(value):
    """A :class:`Material` for a material name, else ``value`` unchanged (numbers, strings of
    numbers)."""
    if isinstance(value, str):
        try:
            float(value)
        except ValueError:
            return material(value)
    return value


def shear_modulus(value, E_source=None) -> float:
    """``G`` in Pa: a number, a material name or :class:`Material`; ``None`` takes the shear
    modulus of the material ``E_source`` (when ``E`` was given as a material)."""
    value = _as_material(value)
    if value is None:
        value = _as_material(E_source)
        if not (isinstance(value, Material) and value.shear_modulus):
            raise InvalidInputError("G (the shear modulus, Pa) is required unless E is a "
                                    "material name with a known shear modulus")
    if isinstance(value, Material):
        value = value.shear_modulus
    G = real_scalar("G", value)
    if G <= 0:
        raise InvalidInputError(f"G (the shear modulus) must be positive (Pa); got {G!r}")
    return G


@dataclass(frozen=True, init=False)
class Beam:
    """An Euler–Bernoulli link: ``Beam(section, E=…, G=…, height_axis=None)``.

    ``E`` (Pa, or a material name / :class:`Material`), ``G`` (Pa; default: the material's).
    The axis and length come from the URDF (:mod:`stiffness_pin.equilibrium`). ``height_axis``
    is the direction of the section's y axis (the ``height`` of a rectangle), a 3-vector in the
    frame of the link's joint, projected onto the plane normal to the axis; it is required when
    ``i_y ≠ i_z`` and irrelevant for round sections.
    """

    section: Section
    E: float
    G: float
    height_axis: np.ndarray | None

    def __init__(self, section: Section, E=None, G=None, *, height_axis=None):
        if not isinstance(section, Section):
            raise InvalidInputError(f"Beam: section must be a Section; got {section!r}")
        if E is None:
            raise InvalidInputError("Beam: E (Young's modulus, Pa, or a material name) is "
                                    "required")
        object.__setattr__(self, "section", section)
        object.__setattr__(self, "E", youngs_modulus(E))
        object.__setattr__(self, "G", shear_modulus(G, E))
        if section.torsion_constant <= 0:
            raise InvalidInputError(f"Beam: section {section.describe()} has no torsion constant")
        axis = None if height_axis is None else as_vector("height_axis", height_axis, 3)
        object.__setattr__(self, "height_axis", axis)

    def local_compliance(self, length: float) -> np.ndarray:
        """The 6×6 tip compliance in the beam axes (x along the beam), module docstring."""
        s, E, G, L = self.section, self.E, self.G, float(length)
        C = np.zeros((6, 6))
        C[0, 0] = L / (E * s.area)
        C[1, 1] = L**3 / (3 * E * s.i_y)
        C[2, 2] = L**3 / (3 * E * s.i_z)
        C[3, 3] = L / (G * s.torsion_constant)
        C[4, 4] = L / (E * s.i_z)
        C[5, 5] = L / (E * s.i_y)
        C[1, 5] = C[5, 1] = L**2 / (2 * E * s.i_y)
        C[2, 4] = C[4, 2] = -(L**2) / (2 * E * s.i_z)
        return C

    def axes(self, segment: np.ndarray, link: str) -> np.ndarray:
        """``R`` = [x̂ ŷ ẑ]: the beam axes in the frame of the link's joint."""
        x = segment / np.linalg.norm(segment)
        round_section = np.isclose(self.section.i_y, self.section.i_z, rtol=1e-12)
        if self.height_axis is None:
            if not round_section:
                raise InvalidInputError(
                    f"links[{link!r}]: a {self.section.describe()} section has i_y ≠ i_z: give "
                    "Beam(..., height_axis=[x, y, z]), the direction of its height (y of the "
                    "section) in the frame of the link's joint")
            guess = np.eye(3)[int(np.argmin(np.abs(x)))]
        else:
            guess = self.height_axis
        y = guess - x * (x @ guess)
        if np.linalg.norm(y) < 1e-9 * max(1.0, np.linalg.norm(guess)):
            raise InvalidInputError(f"links[{link!r}]: height_axis {guess.tolist()} is parallel "
                                    "to the link's axis")
        y /= np.linalg.norm(y)
        return np.column_stack([x, y, np.cross(x, y)])

    def stiffness(self, segment, spring_rotation: np.ndarray, link: str = "link") -> np.ndarray:
        """``K`` (6×6) of the virtual spring: the inverse of :meth:`local_compliance` for the
        segment (3-vector in the link joint's frame), rotated into the spring's axes
        (``spring_rotation``: the spring's axes in that frame)."""
        segment = np.asarray(segment, dtype=float)
        length = float(np.linalg.norm(segment))
        if length < MIN_LENGTH:
            raise InvalidInputError(
                f"links[{link!r}]: zero-length segment (shorter than MIN_LENGTH = "
                f"{MIN_LENGTH:g} m: its joint origin and the distal end coincide at zero "
                "configuration): a Beam needs a length; give a 6×6 stiffness matrix or leave "
                "the link rigid")
        R = spring_rotation.T @ self.axes(segment, link)
        B = np.zeros((6, 6))
        B[:3, :3] = B[3:, 3:] = R
        K_local = np.linalg.inv(self.local_compliance(length))
        K = B @ K_local @ B.T
        return symmetric_part(K)

