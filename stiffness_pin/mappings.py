"""Stiffness mappings between joint space and Cartesian space (Table II of the geometric paper).

With ``J`` the task Jacobian, ``F`` the tip wrench (``[f; m]``, expressed in the frame of ``J``)
and ``τ = Jᵀ F``:

- CT, conventional transformation [17], [18]: ``K_C = J⁻ᵀ K_θ J⁻¹``;
- CCT, conservative congruence transformation (32): ``K_C = J⁻ᵀ (K_θ − K_g) J⁻¹``;
- ECT, exact congruence transformation (57): ``K_C = J⁻ᵀ (K_θ − K_g − Jᵀ c τᵀ) J⁻¹``,
  computed in the virtual-work form (58) ``K_C = J⁻ᵀ (K_θ − K_g) J⁻¹ − c Fᵀ``;
- symmetric, the general symmetric mapping (51): ``K_C = J⁻ᵀ (K_θ + S) J⁻¹``, ``S = Sᵀ``;

where ``K_g[:, k] = (∂J/∂ξ^k)ᵀ F`` (32). Square ``J`` is handled with linear solves, never an
explicit inverse. When ``J`` is not square (``n`` joints, ``m`` task rows) the compliance form is
used: ``C = J (K_θ − K_g)⁻¹ Jᵀ`` and ``K_C = C⁻¹``, valid for ``n ≥ m``; for ``n < m`` there is no
finite Cartesian stiffness in every direction and the result carries only the compliance.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np

from .congruence import (
    MAPPINGS,
    WHAT_K,
    Mapping,
    compliance_from,
    congruence_stiffness,
    ect_stiffness,
    geometric_stiffness_from,
    invert_screened,
    joint_matrix,
    joint_stiffness_from,
)
from .errors import InvalidInputError
from .kinematics import (
    SPACE_DIM,
    SPACE_ROWS,
    Frame,
    Space,
    compute_kinematics,
    gravity_stiffness_from,
    task_frame,
)
from .options import MAX_CONDITION
from .quantities import StiffnessQuantities
from .robot import Robot
from .screening import condition_numbers
from .validation import (
    as_square_matrix,
    as_stiffness_matrix,
    as_vector,
    check_max_condition,
    check_option,
)

Singular = Literal["raise", "pinv"]


@dataclass(eq=False)
class StiffnessResult(StiffnessQuantities):
    """The outcome of :func:`cartesian_stiffness` at one configuration.

    ``K`` is ``None`` only when the arm has fewer joints than task rows (``n < m``); then
    ``finite`` is false, ``note`` says why and ``compliance`` is the (rank-deficient) Cartesian
    compliance. Derived quantities (compliance, condition number, parts, principal stiffnesses)
    are computed on first access.
    """

    K: np.ndarray | None
    J: np.ndarray
    k_theta: np.ndarray
    k_g: np.ndarray
    wrench: np.ndarray
    mapping: str
    frame: str
    space: str
    q: np.ndarray
    c: np.ndarray | None = None
    S: np.ndarray | None = None
    note: str = ""
    pseudo_inverse: bool = False
    dJ: np.ndarray | None = field(default=None, repr=False)
    #: the largest accepted condition number of the call (``inf``: no limit)
    max_condition: float = MAX_CONDITION
    _compliance: np.ndarray | None = field(default=None, repr=False)
    #: the joint-space matrix A of K = J⁻ᵀ A J⁻¹ (square J, not ECT): for the compliance
    _congruence: np.ndarray | None = field(default=None, repr=False)
    #: ``∂g/∂q`` of the link weights when ``gravity=True`` (else ``None``)
    k_gravity: np.ndarray | None = None

    @cached_property
    def compliance(self) -> np.ndarray:
        """``C = K⁻¹`` (m×m), the map from a wrench increment to the tip twist increment."""
        if self._compliance is not None:
            return self._compliance
        K = self.require_stiffness()
        max_condition = self.max_condition
        if self.pseudo_inverse:
            return np.linalg.pinv(K, rcond=self.rcond)
        if self._congruence is not None:
            # C = J A⁻¹ Jᵀ is conditioned like A, while inverting K = J⁻ᵀ A J⁻¹ would square
            # the conditioning of J
            return compliance_from(self.J[None], self._congruence[None],
                                   max_condition=max_condition, hint=_HINT, row_offset=None)[0][0]
        return invert_screened(K[None], what=WHAT_K, max_condition=max_condition,
                               singular="raise", hint=_HINT, row_offset=None)[0][0]

    @cached_property
    def condition_number(self) -> float:
        """The 2-norm condition number of the task Jacobian ``J`` (ratio of singular values)."""
        return float(condition_numbers(self.J[None])[0])

def mapping_parameters(mapping: str, c, S, n: int, m: int):
    """Validate the extra parameter of a mapping: ``c`` (length m) for ECT (57), ``S`` (n×n,
    symmetric) for (51). Returns ``(c, S)`` as arrays, ``None`` where the mapping has none."""
    cv = Sm = None
    if mapping == "ect":
        if c is None:
            raise InvalidInputError(f"c is required for mapping 'ect': a vector of length {m}")
        cv = as_vector("c", c, m)
    elif mapping == "symmetric":
        if S is None:
            raise InvalidInputError(f"S is required for mapping 'symmetric': a ({n}, {n}) matrix")
        Sm = as_square_matrix("S", S, n)
        if not np.allclose(Sm, Sm.T, rtol=1e-10, atol=1e-12 * max(1.0, np.abs(Sm).max())):
            raise InvalidInputError("S must be symmetric for mapping 'symmetric' (51)")
    return cv, Sm


def _task_wrench(wrench, m: int) -> np.ndarray:
    if wrench is None:
        return np.zeros(m)
    return as_vector("wrench", wrench, m)


def geometric_stiffness(robot: Robot, q, wrench, frame: Frame = "body",
                        space: Space = "se3") -> np.ndarray:
    """``K_g`` of (32): ``K_g[:, k] = (∂J/∂ξ^k)ᵀ F``, an (nv, nv) matrix.

    ``wrench`` is ``F = [f; m]`` in ``frame`` (length 6), or the task force of ``space``
    (length 3 on translation, 2 on planar, world axes).
    """
    tf = task_frame(frame, space)
    q = robot.check_configuration(q)
    m = SPACE_DIM[space]
    F = _task_wrench(wrench, m)
    _, dJ = compute_kinematics(robot, q, tf, hessian=True)
    return geometric_stiffness_from(dJ[SPACE_ROWS[space]], F)


def cartesian_stiffness(robot: Robot, q, k_theta, wrench=None, *, mapping: Mapping = "cct",
                        frame: Frame = "body", space: Space = "se3", c=None, S=None,
                        max_condition: float = MAX_CONDITION,
                        singular: Singular = "raise", gravity: bool = False) -> StiffnessResult:
    """Map the joint stiffness ``k_theta`` to the Cartesian stiffness at configuration ``q``.

    Parameters
    ----------
    k_theta:
        ``K_θ``: a scalar, a length-nv vector (diagonal) or an (nv, nv) matrix.
    wrench:
        The tip wrench ``F = [f; m]`` in ``frame`` (se3, length 6) or the task force (length 3
        on translation, 2 on planar). ``None`` means no load.
    mapping:
        ``"ct"``, ``"cct"`` (32), ``"ect"`` (57)/(58) with ``c`` (length m), or ``"symmetric"``
        (51) with ``S`` (nv, nv) symmetric.
    frame, space:
        See :mod:`stiffness_pin.kinematics`; on translation and planar the frame is world_aligned.
    max_condition:
        Largest accepted condition number of ``J`` (and of ``K_θ − K_g`` in the compliance form).
    singular:
        ``"raise"`` (default): a :class:`SingularConfigurationError` carrying the condition number
        when it exceeds ``max_condition``; ``"pinv"``: use Moore–Penrose pseudo-inverses instead
        (singular values below ``1/max_condition`` of the largest are dropped).
    gravity:
        Count the link weights (rigid links, URDF inertias, ``robot.model.gravity``): CCT and ECT
        then use ``K_C = J⁻ᵀ (K_θ − K_g(F) + ∂g/∂q) J⁻¹`` (compliance form for n > m). The sign
        follows from the equilibrium ``K_θ (θ − θ0) + g(θ) = Jᵀ F`` with ``g`` the generalized
        gravity of ``M q̈ + C q̇ + g = τ``: differentiating, ``K_θ dθ + (∂g/∂q) dθ = K_g dθ + Jᵀ
        dF``, so ``Jᵀ dF = (K_θ − K_g + ∂g/∂q) dθ`` and ``dF = K_C dx`` with ``dx = J dθ``
        (Table III row 6 (147) on rigid links; ``∂g/∂q`` from
        ``pin.computeGeneralizedGravityDerivatives``). Refused for CT and (51), which have no
        load term.
    """
    if mapping not in MAPPINGS:
        check_option("mapping", mapping, MAPPINGS)
    check_gravity_mapping(gravity, mapping)
    if singular not in ("raise", "pinv"):
        check_option("singular", singular, ("raise", "pinv"))
    tf = task_frame(frame, space)
    max_condition = check_max_condition(max_condition)
    q = robot.check_configuration(q)
    n, m = robot.nv, SPACE_DIM[space]
    Kt = as_stiffness_matrix("k_theta", k_theta, n)
    F = _task_wrench(wrench, m)
    cv, Sm = mapping_parameters(mapping, c, S, n, m)
    need_hessian = (mapping == "cct" or mapping == "ect") and F.any()
    J, dJ = compute_kinematics(robot, q, tf, hessian=need_hessian)
    if m < 6:  # Pinocchio hands out fresh arrays: only the task rows need copying
        rows = SPACE_ROWS[space]
        J = J[rows].copy()
        dJ = None if dJ is None else dJ[rows].copy()
    Kg = geometric_stiffness_from(dJ, F) if dJ is not None else np.zeros((n, n))
    Kgrav = gravity_stiffness_from(robot, q).copy() if gravity else None
    return stiffness_from_arrays(J, Kt, Kg, F, mapping=mapping, c=cv, S=Sm, frame=tf,
                                 space=space, q=q, max_condition=max_condition,
                                 singular=singular, dJ=dJ, gravity_stiffness=Kgrav)


def check_gravity_mapping(gravity, mapping: str) -> bool:
    """``gravity`` as a bool; :class:`InvalidInputError` unless the mapping has a load term."""
    if not isinstance(gravity, (bool, np.bool_)):
        raise InvalidInputError(f"gravity must be True or False; got {gravity!r}")
    if gravity and mapping not in ("cct", "ect"):
        raise InvalidInputError(
            f"gravity=True needs a mapping with load terms ('cct' or 'ect'); got {mapping!r}")
    return bool(gravity)


def stiffness_from_arrays(J: np.ndarray, k_theta: np.ndarray, k_g: np.ndarray, F: np.ndarray,
                          *, mapping: str = "cct", c=None, S=None, frame: str = "body",
                          space: str = "se3", q=None, max_condition: float = MAX_CONDITION,
                          singular: str = "raise", dJ=None,
                          gravity_stiffness: np.ndarray | None = None) -> StiffnessResult:
    """:func:`cartesian_stiffness` on arrays (no robot, no validation of shapes): the joint matrix
    and the screened congruence of :mod:`stiffness_pin.congruence`, on a stack of one."""
    m, n = J.shape
    A = joint_matrix(mapping, k_theta, k_g, S, gravity_stiffness=gravity_stiffness)
    out = congruence_stiffness(J[None], A[None], max_condition=max_condition, singular=singular,
                               hint=_HINT, row_offset=None)
    K = None if out.K is None else out.K[0]
    C = None if out.C is None else out.C[0]
    note = ""
    if n < m:
        note = (f"the arm has {n} joints for {m} task coordinates: no finite Cartesian "
                "stiffness in every direction; only the compliance is defined "
                "(choose a smaller space, e.g. 'translation' or 'planar')")
    if K is not None and mapping == "ect":
        K = ect_stiffness(K, c, F)
        C = None
    return StiffnessResult(K=K, J=J, k_theta=k_theta, k_g=k_g, wrench=F, mapping=mapping,
                           frame=frame, space=space, q=q, c=c, S=S, note=note,
                           pseudo_inverse=bool(out.bad[0]), dJ=dJ, max_condition=max_condition,
                           _compliance=C, _congruence=A if mapping != "ect" else None,
                           k_gravity=gravity_stiffness)


#: what the single-configuration errors suggest
_HINT = "pass singular='pinv' to use pseudo-inverses"


def joint_stiffness(robot: Robot, q, k_cart, wrench=None, *, mapping: Mapping = "cct",
                    frame: Frame = "body", space: Space = "se3", c=None, S=None) -> np.ndarray:
    """The inverse mapping: the joint stiffness whose Cartesian image is ``k_cart``.

    - CT: ``K_θ = Jᵀ K_C J``; CCT: ``K_θ = Jᵀ K_C J + K_g`` (inverse of (32));
    - ECT: ``K_θ = Jᵀ (K_C + c Fᵀ) J + K_g`` (inverse of (58)); symmetric: ``Jᵀ K_C J − S``.

    For square ``J`` this round-trips exactly with :func:`cartesian_stiffness`. For a redundant
    arm (``n > m``) the joint stiffness is not unique; this returns the one above, whose
    ``Jᵀ K_C J`` part has rank ``m``.
    """
    check_option("mapping", mapping, MAPPINGS)
    tf = task_frame(frame, space)
    q = robot.check_configuration(q)
    n, m = robot.nv, SPACE_DIM[space]
    Kc = as_square_matrix("k_cart", k_cart, m)
    F = _task_wrench(wrench, m)
    J6, dJ6 = compute_kinematics(robot, q, tf, hessian=mapping in ("cct", "ect"))
    rows = SPACE_ROWS[space]
    J = J6[rows]
    cv, Sm = mapping_parameters(mapping, c, S, n, m)
    Kg = geometric_stiffness_from(dJ6[rows], F) if dJ6 is not None else None
    return joint_stiffness_from(J, Kc, Kg, mapping, c=cv, F=F, S=Sm)


def deflection(result: StiffnessResult, wrench) -> np.ndarray:
    """The small tip twist ``δx = C δF`` that the stiffness gives under ``wrench``.

    ``C = K⁻¹`` is ``result.compliance``; the twist is ``[δp; δθ]`` (m, rad) in the result's
    frame, or the task displacement on translation/planar.
    """
    F = as_vector("wrench", wrench, result.compliance.shape[0])
    return result.compliance @ F
