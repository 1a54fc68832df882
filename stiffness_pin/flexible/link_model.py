"""The link model as the user can check it: one row per flexible spring of the augmented model
(:func:`stiffness_pin.equilibrium.flexible_arm`), what ``analyze``, ``sag`` and ``map`` echo.

A row gives the link and its ``role`` (``"link"``, or ``"tool"``: the spring from the tip
frame's parent to the tool point), the segment length ``ℓ`` (m, the segment that the beam
spans, from the link's joint origin to the distal joint origin at zero configuration), the
section (``hollow(0.06, 0.05 m)``) and the moduli ``E``, ``G`` (Pa) of a beam, the mass carried
by the spring (kg) and the six diagonal compliances of the segment. For a beam
(:class:`~stiffness_pin.flexible.beams.Beam`) these are the diagonal of its tip compliance in the
beam axes (x along the segment, :meth:`Beam.local_compliance`)::

    ℓ/(EA),  ℓ³/(3E i_y),  ℓ³/(3E i_z),  ℓ/(GJ),  ℓ/(E i_z),  ℓ/(E i_y)

(axial, the two bendings, m/N; torsion and the two bending rotations, rad/(N·m)); for a 6×6
matrix, the diagonal of its inverse in the spring's coordinates ``PX … RZ``. A unit slip
(``hollow:60,50`` read as 60 m) shows here as compliances ~1e12 times too small.

The **mass carried** is the mass of every body beyond the spring in the augmented model: the
sum of the URDF masses over the subtree of the spring's first virtual joint (``<link>_PX``), the
weight that loads the spring under gravity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..equilibrium import flexible_arm
from .beams import Beam

#: the units of :attr:`LinkModelRow.compliances`, in order
COMPLIANCE_UNITS = ("m/N", "m/N", "m/N", "rad/(N·m)", "rad/(N·m)", "rad/(N·m)")


@dataclass(frozen=True)
class LinkModelRow:
    """One flexible spring of the link model (module docstring).

    ``link`` (URDF name), ``role`` (``"link"`` or ``"tool"``), ``joint`` (the joint that moves
    the link), ``distal`` (the distal joint or tip frame where the spring sits), ``length``
    (m), ``section`` (``"hollow(0.06, 0.05 m)"``, ``"6x6 matrix"``), ``E``, ``G`` (Pa; ``None``
    for a matrix), ``mass_carried`` (kg), ``compliances`` (6,) and ``axes`` (``"beam"``: x along
    the segment; ``"PX..RZ"``: the spring's coordinates).
    """

    link: str
    role: str
    joint: str
    distal: str
    length: float
    section: str
    E: float | None
    G: float | None
    mass_carried: float
    compliances: np.ndarray
    axes: str

    def summary(self) -> dict:
        """Plain numbers and strings (the ``link_model`` objects of the JSON outputs)."""
        return {"link": self.link, "role": self.role, "joint": self.joint,
                "distal": self.distal, "length": self.length, "section": self.section,
                "E": self.E, "G": self.G, "mass_carried": self.mass_carried,
                "compliances": [float(c) for c in self.compliances],
                "compliance_axes": self.axes}


def link_model(robot, *, links=None, passive=()) -> tuple[LinkModelRow, ...]:
    """The rows of the flexible springs of ``robot`` with ``links`` (link name → a beam or a
    6×6 stiffness) and ``passive`` joints, in the order of the augmented model (from the root):
    the arm of :func:`~stiffness_pin.equilibrium.flexible_arm` (cached, the one the stiffness
    and equilibrium functions evaluate). ``()`` without links."""
    arm = flexible_arm(robot, links, passive)
    model = arm.augmented.model
    rows = []
    for lk in sorted(arm.links, key=lambda x: int(x.coordinates[0])):
        first = model.getJointId(f"{lk.name}_PX")
        carried = float(sum(model.inertias[j].mass for j in model.subtrees[first]))
        value = lk.model
        if isinstance(value, Beam):
            rows.append(LinkModelRow(
                lk.name, lk.role, lk.joint, lk.distal, lk.length, value.section.describe(),
                float(value.E), float(value.G), carried,
                np.diag(value.local_compliance(lk.length)).copy(), "beam"))
        else:
            what = "6x6 matrix" if value is None or isinstance(value, (list, tuple, np.ndarray)) \
                else type(value).__name__
            rows.append(LinkModelRow(
                lk.name, lk.role, lk.joint, lk.distal, lk.length, what, None, None, carried,
                np.diag(np.linalg.inv(lk.stiffness)).copy(), "PX..RZ"))
    return tuple(rows)


__all__ = ["COMPLIANCE_UNITS", "LinkModelRow", "link_model"]
