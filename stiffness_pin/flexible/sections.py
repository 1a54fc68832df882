"""Materials and beam cross-sections: the link stiffness [P] (1), ``K = diag(AE/L,
3EI_y/L³, 3EI_z/L³)``, and the section constants of the flexible links (:mod:`.beams`). SI units
(m, Pa, N/m).

Section axes: x along the beam, y and z across it. ``i_y = ∫ y² dA`` resists the deflection
along y and ``i_z = ∫ z² dA`` the deflection along z (the pairing of [P] (1)): named by the
deflection they resist, not by the axis of the bending moment, so our ``i_y`` is what the usual
notation (``I_z = ∫ y² dA``, the second moment about z) calls ``I_z``; ``torsion_constant``
``J`` resists the twist about x (``GJ/ℓ``). A rectangle has its ``height`` along y and its
``width`` along z: where the beam's y axis points is the ``height_axis`` of
:class:`~stiffness_pin.flexible.beams.Beam`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..validation import real_scalar


@dataclass(frozen=True)
class Material:
    """A named material: Young's modulus ``E`` and the shear modulus ``G``, in Pa."""

    name: str
    youngs_modulus: float
    description: str
    shear_modulus: float | None = None


#: room-temperature handbook values (nominal; a real part should use its datasheet): steel
#: E 200 GPa, G 79.3 GPa; aluminium 6061-T6 E 68.9 GPa, G 26 GPa; titanium Ti-6Al-4V
#: E 113.8 GPa, G 44 GPa
MATERIALS: dict[str, Material] = {
    "steel": Material("steel", 200e9, "structural / carbon steel, E ≈ 200 GPa, G ≈ 79.3 GPa",
                      79.3e9),
    "aluminium": Material("aluminium", 68.9e9,
                          "aluminium alloy 6061-T6, E ≈ 68.9 GPa, G ≈ 26 GPa", 26e9),
    "titanium": Material("titanium", 113.8e9,
                         "titanium alloy Ti-6Al-4V, E ≈ 113.8 GPa, G ≈ 44 GPa", 44e9),
}
_MATERIAL_ALIASES = {"aluminum": "aluminium", "aluminium-alloy": "aluminium",
                     "aluminium_alloy": "aluminium", "al": "aluminium", "ti": "titanium"}


def material(name: str) -> Material:
    """The material called ``name``: ``steel``, ``aluminium`` (alias ``aluminum``), ``titanium``."""
    key = str(name).strip().lower()
    key = _MATERIAL_ALIASES.get(key, key)
    if key not in MATERIALS:
        raise InvalidInputError(
            f"material must be one of {', '.join(MATERIALS)}; got {name!r}")
    return MATERIALS[key]


def youngs_modulus(value: float | str | Material) -> float:
    """``E`` in Pa from a number, a material name or a :class:`Material`."""
    if isinstance(value, Material):
        return value.youngs_modulus
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            return material(value).youngs_modulus
    E = real_scalar("youngs_modulus", value)
    if E <= 0:
        raise InvalidInputError(f"youngs_modulus must be positive (Pa); got {E!r}")
    return E


@dataclass(frozen=True)
class Section:
    """A beam cross-section: area ``A`` (m²), the second moments of [P] (1) and the torsion
    constant ``J`` (m⁴).

    [P] (1) pairs ``δy`` with ``3EI_y/L³`` and ``δz`` with ``3EI_z/L³``: here ``i_y = ∫ y² dA`` is
    the second moment that resists the deflection along y and ``i_z = ∫ z² dA`` the one that
    resists the deflection along z. Against the usual notation, where ``I_y = ∫ z² dA`` and
    ``I_z = ∫ y² dA`` are the second moments about the y and z axes (of the bending moments
    ``M_y``, ``M_z``), the names are swapped: our ``i_y`` is the usual ``I_z`` and our ``i_z``
    the usual ``I_y`` (equal for round sections).
    ``torsion_constant`` is Saint-Venant's ``J`` (``GJ`` the torsional rigidity): the polar
    moment for round sections, the series approximation for a rectangle.
    """

    kind: str
    area: float
    i_y: float
    i_z: float
    dimensions: tuple[float, ...]
    torsion_constant: float = 0.0

    def describe(self) -> str:
        dims = ", ".join(f"{d:g}" for d in self.dimensions)
        return f"{self.kind}({dims} m)"


def positive_length(name: str, value) -> float:
    """``value`` as a positive finite length in m; :class:`InvalidInputError` otherwise."""
    v = real_scalar(name, value)
    if v <= 0:
        raise InvalidInputError(f"{name} must be positive (m); got {v!r}")
    return v


def solid_circular_section(diameter: float) -> Section:
    """Solid round bar of diameter ``D``: ``A = πD²/4``, ``I_y = I_z = πD⁴/64``, ``J = πD⁴/32``."""
    D = positive_length("diameter", diameter)
    i = np.pi * D**4 / 64
    return Section("solid", np.pi * D**2 / 4, i, i, (D,), 2 * i)


def hollow_circular_section(outer_diameter: float, inner_diameter: float) -> Section:
    """Tube: ``A = π(D² − d²)/4``, ``I_y = I_z = π(D⁴ − d⁴)/64``, ``J = π(D⁴ − d⁴)/32``, with
    ``0 ≤ d < D``."""
    D = positive_length("outer_diameter", outer_diameter)
    d = real_scalar("inner_diameter", inner_diameter)
    if not 0 <= d < D:
        raise InvalidInputError(
            f"inner_diameter must satisfy 0 <= inner_diameter < outer_diameter = {D!r}; got {d!r}")
    i = np.pi * (D**4 - d**4) / 64
    return Section("hollow", np.pi * (D**2 - d**2) / 4, i, i, (D, d), 2 * i)


def rectangular_section(height: float, width: float) -> Section:
    """Rectangle of ``height`` along y and ``width`` along z: ``A = hw``, ``I_y = wh³/12``,
    ``I_z = hw³/12`` (``I_y`` resists δy, ``I_z`` resists δz, as [P] (1) pairs them).

    Torsion: ``J = a b³ (1/3 − 0.21 (b/a)(1 − b⁴/(12 a⁴)))`` with ``a ≥ b`` the longer and the
    shorter side (Roark's approximation, within 0.5 % of Saint-Venant's series).
    """
    h = positive_length("height", height)
    w = positive_length("width", width)
    a, b = max(h, w), min(h, w)
    J = a * b**3 * (1 / 3 - 0.21 * (b / a) * (1 - b**4 / (12 * a**4)))
    return Section("rect", h * w, w * h**3 / 12, h * w**3 / 12, (h, w), J)


#: the sizes of a robot link's section that are physical (m): outside, a number is a unit slip
#: (millimetres typed for metres); :func:`parse_section` checks them with ``size_range``
SIZE_RANGE = (1e-3, 2.0)
#: the elastic moduli (Pa) a link's E and G may have in a ``--links`` file: from a soft
#: elastomer's (Ecoflex, ~1e5 Pa) to beyond diamond's (~1.2e12 Pa); a modulus typed in GPa or
#: MPa for Pa falls outside (``check_modulus``)
MODULUS_RANGE = (1e4, 1e13)


def check_modulus(name: str, value: float,
                  modulus_range: tuple[float, float] = MODULUS_RANGE) -> float:
    """``value`` (Pa) when it lies in ``modulus_range``, else :class:`InvalidInputError` naming
    ``name`` and, when the value read in GPa (or MPa) falls in range, the value in Pa."""
    lo, hi = modulus_range
    if lo <= value <= hi:
        return value
    hint = next((f"; moduli are in Pa: did you mean {value * f:g} ({value:g} {unit})?"
                 for f, unit in ((1e9, "GPa"), (1e6, "MPa")) if 1e9 <= value * f <= hi), "")
    raise InvalidInputError(f"{name} = {value:g} Pa is outside {lo:g}..{hi:g} Pa (from a soft "
                            f"elastomer to beyond diamond){hint or '; moduli are in Pa'}")
#: the length units a section size may carry (``"60mm"``, ``"6cm"``, ``"0.06m"``): how many of
#: each make a metre (``60mm`` is ``60 / 1000`` m, the nearest double to 0.06 as ``0.06`` is);
#: no inch: SI throughout (1 in = 25.4 mm)
LENGTH_UNITS = {"mm": 1000.0, "cm": 100.0, "m": 1.0}
_UNIT = re.compile(r"(.*?)\s*(mm|cm|m)", re.DOTALL)  # case-sensitive: "Mm" is no millimetre
_SECTION_KINDS = {"solid": (solid_circular_section, 1), "hollow": (hollow_circular_section, 2),
                  "rect": (rectangular_section, 2), "rectangular": (rectangular_section, 2)}


def split_length_unit(item: str) -> tuple[str, float | None]:
    """``"60mm"`` → ``("60", 1000.0)``: the number's text and how many of its unit make a metre
    (:data:`LENGTH_UNITS`; ``None`` when no unit is written: metres)."""
    m = _UNIT.fullmatch(item.strip())
    if m is None:
        return item.strip(), None
    return m.group(1).strip(), LENGTH_UNITS[m.group(2).lower()]


def parse_section(text: str, *, size_range: tuple[float, float] | None = None) -> Section:
    """``solid:D``, ``hollow:D,d`` or ``rect:H,W``, e.g. ``hollow:0.04,0.03`` (metres) or
    ``hollow:40mm,30mm`` (a size may carry ``mm``, ``cm`` or ``m``: :data:`LENGTH_UNITS`).

    ``size_range=(lo, hi)`` (m; :data:`SIZE_RANGE` for a robot's links, as the ``--links`` file
    reads them): every size must lie in ``[lo, hi]`` (a hollow section's inner diameter may also
    be 0), else :class:`InvalidInputError` naming the size and, when dividing the sizes above
    ``hi`` by 1000 brings them in range, the section in metres (``'hollow:60,50'``: did you mean
    ``'hollow:0.06,0.05'``?). ``None`` (default): any positive size ([P]'s primer studies take
    wires of 10 µm).
    """
    kind, _, rest = str(text).partition(":")
    kind = kind.strip().lower()
    items = [split_length_unit(x) for x in rest.split(",") if x.strip()]
    try:
        values = [float(number) / (1.0 if unit is None else unit) for number, unit in items]
    except ValueError:
        values = None
    if kind not in _SECTION_KINDS or values is None or len(values) != _SECTION_KINDS[kind][1]:
        raise InvalidInputError(
            "section must be 'solid:D', 'hollow:D,d' or 'rect:H,W' in metres (or with a unit: "
            f"mm, cm, m); got {text!r}")
    if size_range is not None:
        _check_sizes(text, kind, values, [unit is None for _, unit in items], size_range)
    make, _ = _SECTION_KINDS[kind]
    return make(*values)


def _check_sizes(text: str, kind: str, values: list[float], bare: list[bool],
                 size_range: tuple[float, float]) -> None:
    """The range rule of :func:`parse_section`; ``bare``: the sizes written without a unit."""
    lo, hi = (float(v) for v in size_range)

    def inside(i: int, v: float) -> bool:
        return lo <= v <= hi or (kind == "hollow" and i == 1 and v == 0)

    bad = [i for i, v in enumerate(values) if not inside(i, v)]
    if not bad:
        return
    i = bad[0]
    where = f"section {text!r}: {values[i]:g} m is outside {_length(lo)}..{_length(hi)}"
    guess = [v / 1000 if bare[j] and v > hi else v for j, v in enumerate(values)]
    if all(inside(j, v) for j, v in enumerate(guess)) and \
            (kind != "hollow" or guess[1] < guess[0]):
        suggestion = f"{kind}:" + ",".join(f"{v:g}" for v in guess)
        raise InvalidInputError(f"{where}; sizes are in metres: did you mean {suggestion!r}?")
    raise InvalidInputError(f"{where}; sizes are in metres, or write the unit (e.g. 60mm, 6cm, "
                            "0.06m)")


def _length(metres: float) -> str:
    """``0.001`` → ``"1 mm"``, ``2.0`` → ``"2 m"``."""
    return f"{metres * 1e3:g} mm" if metres < 1 else f"{metres:g} m"


def link_stiffness(section: Section, E: float | str | Material, length: float) -> np.ndarray:
    """The Cartesian stiffness of a link [P] (1): ``diag(AE/L, 3EI_y/L³, 3EI_z/L³)`` (3×3).

    Axial stiffness of a bar and the tip stiffnesses of a cantilever bent along y and along z.
    ``E`` is Young's modulus (Pa, a material name or a :class:`Material`), ``length`` ``L`` (m).
    """
    if not isinstance(section, Section):
        raise InvalidInputError(f"section must be a Section; got {section!r}")
    E = youngs_modulus(E)
    L = positive_length("length", length)
    return np.diag([section.area * E / L, 3 * E * section.i_y / L**3,
                    3 * E * section.i_z / L**3])


__all__ = [
    "LENGTH_UNITS", "MATERIALS", "MODULUS_RANGE", "SIZE_RANGE", "Material", "Section",
    "check_modulus", "hollow_circular_section", "link_stiffness", "material", "parse_section",
    "rectangular_section", "solid_circular_section", "split_length_unit", "youngs_modulus",
]
