"""Stiffness mappings between joint space and Cartesian space ([G] Table II).

With ``J`` the task Jacobian, ``F`` the tip wrench (``[f; m]``, carried into the frame of ``J``)
and ``τ = Jᵀ F``:

- CT, the conventional transformation ``K_C = J⁻ᵀ K_θ J⁻¹``, refs. [17], [18] of [G]:
  J. K. Salisbury, "Active stiffness control of a manipulator in Cartesian coordinates",
  Proc. 19th IEEE Conf. on Decision and Control, 1980 (serial arms, rigid links, the
  flexibility in the joints), and C. Gosselin, "Stiffness mapping for parallel manipulators",
  IEEE Trans. Robotics and Automation, 1990 (the same form on parallel manipulators);
- CCT, the conservative congruence transformation [G] (32): ``K_C = J⁻ᵀ (K_θ − K_g) J⁻¹``
  (ref. [21] of [G]: S.-F. Chen and I. Kao, "Conservative congruence transformation for joint
  and Cartesian stiffness matrices of robotic hands and fingers", Int. J. Robotics Research,
  2000);
- ECT, exact congruence transformation [G] (57): ``K_C = J⁻ᵀ (K_θ − K_g − Jᵀ c τᵀ) J⁻¹``,
  computed in the virtual-work form [G] (58) ``K_C = J⁻ᵀ (K_θ − K_g) J⁻¹ − c Fᵀ``;
- symmetric, the general symmetric mapping [G] (51): ``K_C = J⁻ᵀ (K_θ + S) J⁻¹``, ``S = Sᵀ``;

where ``K_g[:, k] = (∂J/∂ξ^k)ᵀ F`` ([G] (32)). Square ``J`` is handled with linear solves, never
an explicit inverse. When ``J`` is not square (``n`` joints, ``m`` task rows) the compliance form
is used: ``C = J (K_θ − K_g)⁻¹ Jᵀ`` and ``K_C = C⁻¹``, valid for ``n ≥ m``; for ``n < m`` there
is no finite Cartesian stiffness in every direction and the result carries only the compliance.

Loads follow the one rule of docs/conventions.md: a wrench is given in ``wrench_frame`` (default
``"world_aligned"``, a force at the tip point in world axes), carried into the frame of ``J`` at
the tip placement (:func:`stiffness_pin.frames.wrench_in_frame`); the result is expressed in
``frame`` (default ``"body"``) and ``result.wrench`` is the wrench in that frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .congruence import (
    WHAT_J,
    WHAT_K,
    compliance_from,
    congruence_stiffness,
    ect_stiffness,
    geometric_stiffness_from,
    invert_screened,
    joint_matrix,
    joint_stiffness_from,
)
from .errors import InvalidInputError
from .frames import check_wrench_frame, wrench_in_frame
from .kinematics import compute_kinematics, gravity_stiffness_from, task_frame
from .options import (
    FRAME,
    MAPPINGS,
    MAX_CONDITION,
    SPACE_DIM,
    SPACE_ROWS,
    WRENCH_FRAME,
    Frame,
    Mapping,
    Singular,
    Space,
)
from .quantities import StiffnessQuantities, is_symmetric_matrix
from .robot import Robot
from .screening import condition_numbers, singular_error
from .validation import (
    as_square_matrix,
    as_stiffness_matrix,
    as_vector,
    check_bool,
    check_max_condition,
    check_option,
    check_singular,
)


@dataclass(frozen=True, eq=False)
class StiffnessResult(StiffnessQuantities):
    """The outcome of :func:`cartesian_stiffness` at one configuration (frozen).

    ``K`` is ``None`` only when the arm has fewer joints than task rows (``n < m``); then
    ``finite`` is false, ``note`` says why and ``compliance`` is the (rank-deficient) Cartesian
    compliance. ``singular`` is true when the call needed its ``singular=`` policy (``policy``):
    pseudo-inverses (``"pinv"``) or a NaN result (``"mask"``). ``wrench`` is the wrench in
    ``frame`` (the frame of ``J`` and ``K``). Derived quantities (compliance, condition number,
    parts, principal stiffnesses) are computed on first access.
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
    #: whether ``singular=`` was needed (pseudo-inverses or NaN)
    singular: bool = False
    #: the ``singular=`` option of the call: ``"raise"``, ``"pinv"`` or ``"mask"``
    policy: str = "raise"
    dJ: np.ndarray | None = field(default=None, repr=False)
    #: the largest accepted condition number of the call (``inf``: no limit)
    max_condition: float = MAX_CONDITION
    #: the tip placement at ``q`` in the world: position (3,) and rotation (3, 3)
    tip_position: np.ndarray | None = field(default=None, repr=False)
    tip_rotation: np.ndarray | None = field(default=None, repr=False)
    _compliance: np.ndarray | None = field(default=None, repr=False)
    #: the joint-space matrix A of K = J⁻ᵀ A J⁻¹ (square J, not ECT): for the compliance
    _congruence: np.ndarray | None = field(default=None, repr=False)
    #: ``∂g/∂q`` of the link weights when ``gravity=True`` (else ``None``)
    k_gravity: np.ndarray | None = None

    @cached_property
    def compliance(self) -> np.ndarray:
        """``C = K⁻¹`` (m×m), the map from a wrench increment to the tip twist increment (NaN
        when masked, the pseudo-inverse with ``singular="pinv"``)."""
        if self._compliance is not None:
            return self._compliance
        K = self.require_stiffness()
        max_condition = self.max_condition
        if self.singular:
            if self.policy == "pinv":
                return np.linalg.pinv(K, rcond=self.rcond)
            return np.full_like(K, np.nan)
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

    def summary(self) -> dict:
        """Plain numbers and strings: mapping, frame, space, whether ``singular=`` was needed,
        the condition number of ``J`` and, when ``K`` exists, its largest skew ratio
        ``‖skew K‖_F / ‖K‖_F`` and the force-only principal stiffnesses (N/m)."""
        out = {"mapping": self.mapping, "frame": self.frame, "space": self.space,
               "finite": self.finite, "singular": bool(self.singular), "policy": self.policy,
               "max_condition": float(self.max_condition),
               "condition_number": self.condition_number, "note": self.note}
        if self.K is not None and np.isfinite(self.K).all():
            norm = float(np.linalg.norm(self.K))
            out["skew_ratio"] = float(np.linalg.norm(self.skew)) / norm if norm > 0 else 0.0
            try:
                out["principal_stiffnesses"] = [float(x) for x in self.principal_stiffnesses]
            except Exception:  # a singular C_tt: the stiffness itself is still reported
                out["principal_stiffnesses"] = None
        return out


def mapping_parameters(mapping: str, c, S, n: int, m: int):
    """Validate the extra parameter of a mapping: ``c`` (length m) for ECT [G] (57), ``S`` (n×n,
    symmetric to :data:`~stiffness_pin.options.SYMMETRY_RTOL`) for [G] (51).

    Returns
    -------
    (c, S)
        As arrays, ``None`` where the mapping has none.

    Raises
    ------
    InvalidInputError
        A missing, misshapen, non-finite or (``S``) non-symmetric parameter.
    """
    cv = Sm = None
    if mapping == "ect":
        if c is None:
            raise InvalidInputError(f"c is required for mapping 'ect': a vector of length {m}")
        cv = as_vector("c", c, m)
    elif mapping == "symmetric":
        if S is None:
            raise InvalidInputError(f"S is required for mapping 'symmetric': a ({n}, {n}) matrix")
        Sm = as_square_matrix("S", S, n)
        if not is_symmetric_matrix(Sm):
            raise InvalidInputError("S must be symmetric for mapping 'symmetric' ([G] (51))")
    return cv, Sm


def check_gravity_mapping(gravity, mapping: str) -> bool:
    """``gravity`` as a bool (:func:`~stiffness_pin.validation.check_bool`);
    :class:`InvalidInputError` when it is true for a mapping without a load term."""
    gravity = check_bool("gravity", gravity)
    if gravity and mapping not in ("cct", "ect"):
        raise InvalidInputError(
            f"gravity=True needs a mapping with load terms ('cct' or 'ect'); got {mapping!r}")
    return gravity


def resolve_space(robot: Robot, space) -> str:
    """``space``, or the robot's ``default_space`` for ``None`` (docs/conventions.md)."""
    return robot.default_space if space is None else space


def _loaded_kinematics(robot: Robot, q: np.ndarray, wrench, wrench_frame: str, tf: str,
                       space: str, hessian_if_loaded: bool):
    """The validated task wrench in ``tf``, ``J`` (6, nv), ``dJ`` (or ``None``) and the tip
    placement, from one pass of Pinocchio (the placement is ``data.oMf`` after it)."""
    m = SPACE_DIM[space]
    F = np.zeros(m) if wrench is None else as_vector("wrench", wrench, m)
    loaded = bool(F.any())
    J, dJ = compute_kinematics(robot, q, tf, hessian=hessian_if_loaded and loaded)
    M = robot.data.oMf[robot.tip_id]
    R, p = M.rotation.copy(), M.translation.copy()
    if loaded:
        F = wrench_in_frame(F, R, p, wrench_frame, tf, space)
    return F, J, dJ, R, p


def geometric_stiffness(robot: Robot, q, wrench, *, wrench_frame: Frame = WRENCH_FRAME,
                        frame: Frame = FRAME, space: Space | None = None) -> np.ndarray:
    """``K_g`` of [G] (32): ``K_g[:, k] = (∂J/∂ξ^k)ᵀ F``, an (nv, nv) matrix.

    Parameters
    ----------
    robot, q:
        The robot and its configuration ``(nq,)``.
    wrench:
        ``F = [f; m]`` (length 6) given in ``wrench_frame``, or the task force of ``space``
        (length 3 on translation, 2 on planar, world axes).
    wrench_frame:
        The frame of ``wrench`` (default ``"world_aligned"``); carried into the frame of ``J``.
    frame, space:
        The frame of ``J`` (default ``"body"``) and the task space (``None``: the robot's).

    Returns
    -------
    numpy.ndarray
        ``K_g`` (nv, nv), not symmetric in general.

    Raises
    ------
    InvalidInputError
        A wrong shape, a non-finite entry or an unknown option.
    """
    space = resolve_space(robot, space)
    tf = task_frame(frame, space)
    check_wrench_frame(wrench_frame, space)
    q = robot.check_configuration(q)
    F, _, dJ, _, _ = _loaded_kinematics(robot, q, wrench, wrench_frame, tf, space, True)
    if dJ is None:
        return np.zeros((robot.nv, robot.nv))
    return geometric_stiffness_from(dJ[SPACE_ROWS[space]], F)


def cartesian_stiffness(robot: Robot, q, k_theta, wrench=None, *,
                        wrench_frame: Frame = WRENCH_FRAME, frame: Frame = FRAME,
                        space: Space | None = None, mapping: Mapping = "cct", c=None, S=None,
                        gravity: bool = False, max_condition: float = MAX_CONDITION,
                        singular: Singular = "raise") -> StiffnessResult:
    """Map the joint stiffness ``k_theta`` to the Cartesian stiffness at configuration ``q``.

    Parameters
    ----------
    robot, q:
        The robot and its configuration ``(nq,)``.
    k_theta:
        ``K_θ``: a scalar, a length-nv vector (diagonal) or an (nv, nv) matrix.
    wrench:
        The tip wrench ``F = [f; m]`` (se3, length 6) or the task force (length 3 on
        translation, 2 on planar, world axes). ``None`` means no load.
    wrench_frame:
        The frame ``wrench`` is given in (default ``"world_aligned"``: a force at the tip point
        in world axes, what a weight or a tool force is); it is carried into ``frame`` at the tip
        placement. Outside se3 only ``"world_aligned"``.
    frame:
        The frame of ``J``, ``K`` and the result's ``wrench`` (default ``"body"``); on
        translation and planar the frame is world_aligned.
    space:
        The task space (``None``: ``robot.default_space``).
    mapping:
        ``"ct"``, ``"cct"`` ([G] (32)), ``"ect"`` ([G] (57)/(58)) with ``c`` (length m), or
        ``"symmetric"`` ([G] (51)) with ``S`` (nv, nv) symmetric.
    gravity:
        Count the link weights (rigid links, URDF inertias, ``robot.model.gravity``): CCT and ECT
        then use ``K_C = J⁻ᵀ (K_θ − K_g(F) + ∂g/∂q) J⁻¹`` (compliance form for n > m). The sign
        follows from the equilibrium ``K_θ (θ − θ0) + g(θ) = Jᵀ F`` with ``g`` the generalized
        gravity of ``M q̈ + C q̇ + g = τ``: differentiating, ``K_θ dθ + (∂g/∂q) dθ = K_g dθ + Jᵀ
        dF``, so ``Jᵀ dF = (K_θ − K_g + ∂g/∂q) dθ`` and ``dF = K_C dx`` with ``dx = J dθ``
        ([G] Table III row 6, (147), on rigid links; ``∂g/∂q`` from
        ``pin.computeGeneralizedGravityDerivatives``). Refused for CT and [G] (51), which have no
        load term.
    max_condition:
        Largest accepted condition number of ``J`` (and of ``K_θ − K_g`` in the compliance form).
    singular:
        ``"raise"`` (default): a :class:`SingularConfigurationError` carrying the condition number
        and the limit; ``"pinv"``: Moore–Penrose pseudo-inverses (singular values below
        ``1/max_condition`` of the largest dropped); ``"mask"``: a NaN ``K`` (and compliance).
        ``result.singular`` says whether it was needed.

    Returns
    -------
    StiffnessResult

    Raises
    ------
    InvalidInputError
        A wrong shape, a non-finite entry, a non-boolean ``gravity`` or an unknown option.
    SingularConfigurationError
        With ``singular="raise"``, when a matrix to invert exceeds ``max_condition``.
    """
    if mapping not in MAPPINGS:
        check_option("mapping", mapping, MAPPINGS)
    gravity = check_gravity_mapping(gravity, mapping)
    singular = check_singular(singular)
    space = resolve_space(robot, space)
    tf = task_frame(frame, space)
    check_wrench_frame(wrench_frame, space)
    max_condition = check_max_condition(max_condition)
    q = robot.check_configuration(q)
    n, m = robot.nv, SPACE_DIM[space]
    Kt = as_stiffness_matrix("k_theta", k_theta, n)
    cv, Sm = mapping_parameters(mapping, c, S, n, m)
    F, J, dJ, R, p = _loaded_kinematics(robot, q, wrench, wrench_frame, tf, space,
                                        mapping == "cct" or mapping == "ect")
    if m < 6:  # Pinocchio hands out fresh arrays: only the task rows need copying
        rows = SPACE_ROWS[space]
        J = J[rows].copy()
        dJ = None if dJ is None else dJ[rows].copy()
    Kg = geometric_stiffness_from(dJ, F) if dJ is not None else np.zeros((n, n))
    Kgrav = gravity_stiffness_from(robot, q).copy() if gravity else None
    return stiffness_from_arrays(J, Kt, Kg, F, mapping=mapping, c=cv, S=Sm, frame=tf,
                                 space=space, q=q, max_condition=max_condition,
                                 singular=singular, dJ=dJ, gravity_stiffness=Kgrav,
                                 tip_position=p, tip_rotation=R)


def stiffness_from_arrays(J: np.ndarray, k_theta: np.ndarray, k_g: np.ndarray, F: np.ndarray,
                          *, mapping: str = "cct", c=None, S=None, frame: str = FRAME,
                          space: str = "se3", q=None, max_condition: float = MAX_CONDITION,
                          singular: str = "raise", dJ=None,
                          gravity_stiffness: np.ndarray | None = None,
                          tip_position: np.ndarray | None = None,
                          tip_rotation: np.ndarray | None = None) -> StiffnessResult:
    """:func:`cartesian_stiffness` on arrays (no robot, no validation of shapes): the joint matrix
    and the screened congruence of :mod:`stiffness_pin.congruence`, on a stack of one. ``F`` is
    the wrench in the frame of ``J``."""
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
    bad = bool(out.bad[0])
    if bad and singular == "mask" and C is None and K is not None:
        C = np.full_like(K, np.nan)
    return StiffnessResult(K=K, J=J, k_theta=k_theta, k_g=k_g, wrench=F, mapping=mapping,
                           frame=frame, space=space, q=q, c=c, S=S, note=note, singular=bad,
                           policy=singular, dJ=dJ, max_condition=max_condition,
                           tip_position=tip_position, tip_rotation=tip_rotation,
                           _compliance=C, _congruence=A if mapping != "ect" else None,
                           k_gravity=gravity_stiffness)


#: what the single-configuration errors suggest
_HINT = "pass singular='pinv' to use pseudo-inverses or 'mask' for a NaN result"


def joint_stiffness(robot: Robot, q, k_cart, wrench=None, *, wrench_frame: Frame = WRENCH_FRAME,
                    frame: Frame = FRAME, space: Space | None = None, mapping: Mapping = "cct",
                    c=None, S=None, max_condition: float = MAX_CONDITION,
                    singular: Singular = "raise") -> np.ndarray:
    """The inverse mapping: the joint stiffness whose Cartesian image is ``k_cart``.

    - CT: ``K_θ = Jᵀ K_C J``; CCT: ``K_θ = Jᵀ K_C J + K_g`` (inverse of [G] (32));
    - ECT: ``K_θ = Jᵀ (K_C + c Fᵀ) J + K_g`` (inverse of [G] (58)); symmetric:
      ``Jᵀ K_C J − S`` (inverse of [G] (51)).

    For square ``J`` this round-trips exactly with :func:`cartesian_stiffness`. For a redundant
    arm (``n > m``) the joint stiffness is not unique; this returns the one above, whose
    ``Jᵀ K_C J`` part has rank ``m``.

    Parameters
    ----------
    robot, q, k_cart:
        The robot, its configuration ``(nq,)`` and the Cartesian stiffness ``(m, m)`` in
        ``frame``.
    wrench, wrench_frame, frame, space, mapping, c, S:
        As for :func:`cartesian_stiffness`.
    max_condition, singular:
        Where the task Jacobian is singular (2-norm condition number above ``max_condition``)
        no joint stiffness maps to ``k_cart`` (the forward image does not exist):
        ``"raise"`` (default) a :class:`SingularConfigurationError`; ``"pinv"`` the formula
        above all the same (its pseudo-inverse image is ``k_cart`` projected on the range of
        ``J``); ``"mask"`` a NaN matrix.

    Returns
    -------
    numpy.ndarray
        ``K_θ`` (nv, nv).

    Raises
    ------
    InvalidInputError
        A wrong shape, a non-finite entry or an unknown option.
    SingularConfigurationError
        With ``singular="raise"`` at a singular configuration.
    """
    check_option("mapping", mapping, MAPPINGS)
    singular = check_singular(singular)
    max_condition = check_max_condition(max_condition)
    space = resolve_space(robot, space)
    tf = task_frame(frame, space)
    check_wrench_frame(wrench_frame, space)
    q = robot.check_configuration(q)
    n, m = robot.nv, SPACE_DIM[space]
    Kc = as_square_matrix("k_cart", k_cart, m)
    cv, Sm = mapping_parameters(mapping, c, S, n, m)
    F, J6, dJ6, _, _ = _loaded_kinematics(robot, q, wrench, wrench_frame, tf, space,
                                          mapping in ("cct", "ect"))
    rows = SPACE_ROWS[space]
    J = J6[rows]
    cond = float(condition_numbers(J[None])[0])
    if not cond <= max_condition:
        if singular == "raise":
            raise singular_error(WHAT_J, J, max_condition, hint=_HINT)
        if singular == "mask":
            return np.full((n, n), np.nan)
    Kg = geometric_stiffness_from(dJ6[rows], F) if dJ6 is not None else None
    return joint_stiffness_from(J, Kc, Kg, mapping, c=cv, F=F, S=Sm)


def deflection(result: StiffnessResult, wrench, *,
               wrench_frame: Frame = WRENCH_FRAME) -> np.ndarray:
    """The small tip twist ``δx = C δF`` that the stiffness gives under ``wrench``.

    Parameters
    ----------
    result:
        A :class:`StiffnessResult` (its compliance ``C = K⁻¹`` and tip placement are used).
    wrench:
        ``δF`` (length m) given in ``wrench_frame`` (default ``"world_aligned"``), carried into
        ``result.frame`` at the tip placement.

    Returns
    -------
    numpy.ndarray
        The twist ``[δp; δθ]`` (m, rad) in ``result.frame``, or the task displacement on
        translation/planar.

    Raises
    ------
    InvalidInputError
        A wrong shape, a non-finite entry or an unknown ``wrench_frame``.
    """
    check_wrench_frame(wrench_frame, result.space)
    F = as_vector("wrench", wrench, result.compliance.shape[0])
    if result.space == "se3" and wrench_frame != result.frame:
        if result.tip_rotation is None:
            raise InvalidInputError("this result carries no tip placement: pass the wrench "
                                    f"in its frame, wrench_frame={result.frame!r}")
        F = wrench_in_frame(F, result.tip_rotation, result.tip_position, wrench_frame,
                            result.frame, result.space)
    return result.compliance @ F
