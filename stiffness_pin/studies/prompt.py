"""The PROMPT procedure of [P], faithfully, and an honest comparison with the physics.

Source: [P], "Primer Regulated and Oriented Modeling and Parameter Tuning for Stiffness Modeling in
Robotics" (equations cited ``[P] (N)``); the geometric paper [G] is "A Geometric Framework for
Stiffness Mappings of Compliant Robotic Systems on the Special Euclidean Group". Where [P]'s OCR
text is garbled the reading used is stated where it applies (and listed in
docs/guides/prompt.md).

The paper's procedure, for the planar two-link arm with a wrist joint at the tip (Appendix I,
task coordinates ``(x, y, φ)``) loaded by a known payload ``F_y``:

(i)   split [P] (1) ``F = K ΔX`` into the *virtual pivotal* equation [P] (5)
      ``[K11 K22 K33] ΔX = F_v`` (``F_v = F_x + F_y + F_z`` unknown) and the *constraint enzyme*
      equation [P] (6) ``[0 K22 0] ΔX = F_y``;
(ii)  the primer adapter [P] (7) ``h = F_y / (K22 (K11/K22 − 1))`` by Hegde's primer value (HPV)
      theorem (Appendix II, :func:`~stiffness_pin.studies.primer.primer_value`);
(iii) the deflection ``ΔX = [−h, (K11/K22 − 1) h, (K22/K33 + 1) h]`` (the text prints
      ``K22/K23``: read ``K22/K33``);
(iv)  the force ``F = [K11 δx, F_y, K33 δz]`` (the text prints ``δ11``: read ``δx``), then the
      complementary stiffness ``K_c`` [P] (8), ``K_c[:, k] = (∂J/∂θ_k)ᵀ F`` (the ``K_g`` of
      [G] (32)), and the joint stiffness [P] (4) ``K_θ = K_c + Jᵀ K J``, the inverse of the CCT
      [G] (32);
(v)   the joint rotation from the first row [P] (10) of ``Jᵀ F = K_θ Δθ`` [P] (9), solved by the
      HPV theorem with ``b = (Jᵀ F)_1`` known: ``h_θ = (Jᵀ F)_1 / K_θ13``;
then the tuning of [P] Sec. 4: ``K_θT = K_θ − diag(λ)`` with ``K_θT Δθ = Jᵀ F`` ([P] (11)).

Every function takes the arm first: :func:`wrist_arm` builds the paper's arm (any ``l1``, ``l2``)
through Pinocchio; the Jacobian and its derivative are Pinocchio's (rows x, y and the rotation
about z of the ``world_aligned`` Jacobian), and the tests check that they equal the closed forms
of Appendix I (:func:`appendix_jacobian`). ``theta`` are the joint coordinates (θ1, θ2[, θ3]).

:func:`compare_prompt` puts the procedure beside the same physics solved directly: the payload
alone (``F = [0, F_y, 0]``), ``ΔX = K⁻¹ F`` from [P] (1), and the joint rotation of [P] (9) with
the CCT-consistent joint stiffness ``K_θ = Jᵀ K J + K_g(F)`` solved as a linear system.

Units: SI (m, N, Pa, rad). The third task coordinate is the rotation φ about z; the paper pairs
it with ``3EI_z/L³`` of [P] (1) and calls the third force component ``F_z``. That pairing is kept
as printed (so the third "force" acts as a moment about z, in N·m, and the third stiffness is used
in N·m/rad with the value of ``3EI_z/L³``): it is what the procedure does, and the comparison
uses the same stiffness so that it measures the procedure, not this choice.

The theorem lives in :mod:`~stiffness_pin.studies.primer` and the link stiffness [P] (1) in
:mod:`~stiffness_pin.flexible.sections`; both are re-exported here.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..congruence import geometric_stiffness_from, joint_stiffness_from
from ..errors import InvalidInputError
from ..flexible.sections import (
    MATERIALS,
    Material,
    Section,
    hollow_circular_section,
    link_stiffness,
    material,
    parse_section,
    positive_length,
    rectangular_section,
    solid_circular_section,
    youngs_modulus,
)
from ..kinematics import jacobian, jacobian_derivative
from ..options import MAX_CONDITION
from ..quantities import symmetric_part
from ..robot import Robot, build_robot
from ..screening import solve_screened
from ..validation import (
    as_float_array,
    as_stiffness_matrix,
    as_vector,
    check_finite,
    check_max_condition,
)
from .errors import (
    DegenerateInputError,
    EqualStiffnessError,
    UntunableError,
    ZeroAdapterDenominatorError,
    ZeroCoefficientError,
)
from .options import PROMPT_FY, PROMPT_L1, PROMPT_L2, PROMPT_THETA
from .primer import DEGENERATE_RTOL, primer_ratios, primer_value, real_scalar

#: link lengths of the two-link arm ([G] Sec. VI-A), the default arm (m; home: .options)
L1, L2 = PROMPT_L1, PROMPT_L2
#: rows of the world_aligned Jacobian ([v; ω]) that make the task coordinates (x, y, φ)
TASK_ROWS = (0, 1, 5)


# -- the arm of Appendix I -----------------------------------------------------------------------

def wrist_arm_urdf(l1: float = L1, l2: float = L2) -> str:
    """URDF text of the planar two-link arm with a revolute wrist at the tip, all joints about z.

    ``joint1`` at the base, ``joint2`` at ``l1`` along link 1, ``wrist`` at ``l2`` along link 2,
    the tip frame ``tip`` on the wrist axis (so the wrist moves φ only, as in Appendix I). Each
    link carries 1 kg as a slender rod so that dynamics are defined; statics do not use mass.
    """
    l1 = positive_length("l1", l1)
    l2 = positive_length("l2", l2)

    def rod(name: str, length: float) -> str:
        izz = length**2 / 12  # 1 kg slender rod about its centre
        return (f'  <link name="{name}">\n    <inertial>\n'
                f'      <origin xyz="{length / 2!r} 0 0" rpy="0 0 0"/>\n'
                f'      <mass value="1.0"/>\n'
                f'      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="{izz:.8g}" iyz="0"'
                f' izz="{izz:.8g}"/>\n'
                f'    </inertial>\n  </link>\n')

    def joint(name: str, parent: str, child: str, x: float) -> str:
        return (f'  <joint name="{name}" type="revolute">\n'
                f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
                f'    <origin xyz="{x!r} 0 0" rpy="0 0 0"/>\n    <axis xyz="0 0 1"/>\n'
                f'    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="10"/>\n'
                f'  </joint>\n')

    return (
        '<?xml version="1.0"?>\n'
        f'<!-- The planar two-link arm of Appendix I of the PROMPT paper: l1 = {l1!r} m, '
        f'l2 = {l2!r} m,\n     revolute joints about z and a revolute wrist at the tip; '
        'task coordinates (x, y, phi).\n     Generated by stiffness_pin.prompt.wrist_arm_urdf. '
        '-->\n'
        '<robot name="two_link_wrist">\n  <link name="base"/>\n'
        + rod("link1", l1) + rod("link2", l2)
        + '  <link name="tip">\n    <inertial>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
          '      <mass value="0.1"/>\n'
          '      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>\n'
          '    </inertial>\n  </link>\n'
        + joint("joint1", "base", "link1", 0.0) + joint("joint2", "link1", "link2", l1)
        + joint("wrist", "link2", "tip", l2)
        + '</robot>\n'
    )


@lru_cache(maxsize=16)
def _cached_arm(l1: float, l2: float) -> Robot:
    return build_robot(wrist_arm_urdf(l1, l2), name="two_link_wrist",
                       source=f"two_link_wrist(l1={l1!r}, l2={l2!r})", tip="tip")


def wrist_arm(l1: float = L1, l2: float = L2) -> Robot:
    """The arm of :func:`wrist_arm_urdf` built through Pinocchio (``build_robot``); cached.

    ``robots/two_link_wrist.urdf`` is the same text for the default lengths (the catalog's
    ``two-link-wrist``): ``wrist_arm()`` is the paper's arm, the first argument of
    :func:`prompt_procedure` and :func:`compare_prompt`.
    """
    return _cached_arm(positive_length("l1", l1), positive_length("l2", l2))


def wrist_coordinates(theta) -> np.ndarray:
    """``theta`` (θ1, θ2) or (θ1, θ2, θ3) in rad as a length-3 vector (θ3, the wrist, defaults
    to 0; it does not change J)."""
    arr = as_float_array("theta", theta)
    if arr.ndim != 1 or arr.shape[0] not in (2, 3):
        raise InvalidInputError(
            f"theta must be the joint angles (θ1, θ2) or (θ1, θ2, θ3) in rad; got shape "
            f"{arr.shape}")
    check_finite("theta", arr)
    return np.append(arr, 0.0) if arr.shape[0] == 2 else arr.astype(float, copy=True)


def _check_arm(robot) -> Robot:
    if not isinstance(robot, Robot):
        raise InvalidInputError(f"robot must be a Robot with 3 joints (two links and a wrist), "
                                f"e.g. wrist_arm(); got {type(robot).__name__}")
    if robot.nv != 3:
        raise InvalidInputError(f"robot must have 3 joints (two links and a wrist); {robot.name} "
                                f"has nv={robot.nv}")
    return robot


def task_kinematics(robot: Robot, theta) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio's task Jacobian ``J`` (3, 3) and ``dJ`` (3, 3, 3), ``dJ[:, j, k] = ∂J[:, j]/∂θ_k``.

    Rows x, y and the rotation about z (``TASK_ROWS``) of the ``world_aligned`` Jacobian and of
    its derivative from :mod:`stiffness_pin.kinematics`, at the joint coordinates ``theta``.
    """
    theta = wrist_coordinates(theta)
    robot = _check_arm(robot)
    q = robot.configuration_from_theta(theta)
    rows = list(TASK_ROWS)
    return (jacobian(robot, q, frame="world_aligned")[rows],
            jacobian_derivative(robot, q, frame="world_aligned")[rows])


def appendix_jacobian(l1: float, l2: float, theta) -> np.ndarray:
    """The closed form of Appendix I (the paper prints its transpose; rows x, y, φ)::

        J = [[−l1 s1 − l2 s12, −l2 s12, 0],
             [ l1 c1 + l2 c12,  l2 c12, 0],
             [ 1,               1,      1]]
    """
    t1, t2, _ = wrist_coordinates(theta)
    s1, c1, s12, c12 = np.sin(t1), np.cos(t1), np.sin(t1 + t2), np.cos(t1 + t2)
    return np.array([[-l1 * s1 - l2 * s12, -l2 * s12, 0.0],
                     [l1 * c1 + l2 * c12, l2 * c12, 0.0],
                     [1.0, 1.0, 1.0]])


def appendix_jacobian_derivative(l1: float, l2: float, theta) -> np.ndarray:
    """``∂J/∂θ_k`` of :func:`appendix_jacobian` (Appendix I; ``∂J/∂θ_3 = 0``), as (3, 3, 3)."""
    t1, t2, _ = wrist_coordinates(theta)
    s1, c1, s12, c12 = np.sin(t1), np.cos(t1), np.sin(t1 + t2), np.cos(t1 + t2)
    dJ = np.zeros((3, 3, 3))
    d2 = np.array([[-l2 * c12, -l2 * c12, 0.0], [-l2 * s12, -l2 * s12, 0.0], [0.0, 0.0, 0.0]])
    dJ[:, :, 0] = [[-l1 * c1 - l2 * c12, -l2 * c12, 0.0],
                   [-l1 * s1 - l2 * s12, -l2 * s12, 0.0], [0.0, 0.0, 0.0]]
    dJ[:, :, 1] = d2
    return dJ


# -- the procedure -------------------------------------------------------------------------------

def tuning_multipliers(k_theta, delta_theta, tau) -> np.ndarray:
    """The tuners ``λ`` of [P] Sec. 4 such that ``(K_θ − diag(λ)) Δθ = τ``.

    ``λ_i = ((K_θ Δθ)_i − τ_i) / Δθ_i``. Sign correction: the paper prints
    ``λ_i = (J_ij F − K_θ Δθ) / Δθ``, the opposite sign, which with ``K_θT = K_θ − diag(λ)``
    would double the residual of [P] (9) instead of removing it; its stated goal, [P] (11) with
    ``K_θT Δθ = Jᵀ F``, is what is implemented (docs/guides/prompt.md).

    Raises :class:`UntunableError` when some ``Δθ_i`` is zero (relative to max|Δθ|, 1e-12).
    """
    K = as_stiffness_matrix("k_theta", k_theta, 3)
    dtheta = as_vector("delta_theta", delta_theta, 3)
    tau = as_vector("tau", tau, 3)
    scale = float(np.max(np.abs(dtheta)))
    for i in range(3):
        if scale == 0.0 or abs(dtheta[i]) <= DEGENERATE_RTOL * scale:
            why = ("Δθ = 0 (no load reaches the first row of [P] (9): (Jᵀ F)_1 = 0)" if scale == 0.0
                   else f"Δθ_{i + 1} = {dtheta[i]!r}")
            raise UntunableError(
                f"the tuner λ_{i + 1} = ((K_θ Δθ)_{i + 1} − (Jᵀ F)_{i + 1}) / Δθ_{i + 1} of "
                f"[P] Sec. 4 is undefined: {why}", i)
    return (K @ dtheta - tau) / dtheta


@dataclass(frozen=True)
class PromptResult:
    """Every quantity of the PROMPT procedure at one configuration (task order x, y, φ)."""

    #: the joint coordinates (θ1, θ2, θ3), rad
    theta: np.ndarray
    #: [P] (1) stiffness (3, 3), diagonal
    k_x: np.ndarray
    f_y: float
    #: (i) pivotal coefficients [P] (5), constraint coefficients [P] (6) and its right-hand side F_y
    pivotal: np.ndarray
    constraint: np.ndarray
    #: (ii) primer adapter [P] (7)
    h: float
    #: (iii) deflection ΔX = [δx, δy, δφ]
    delta_x: np.ndarray
    #: (iv) force F = [K11 δx, F_y, K33 δφ] and the pivotal right-hand side F_v = ΣF = K33 h
    force: np.ndarray
    f_v: float
    J: np.ndarray
    dJ: np.ndarray
    #: K_c of [P] (8) (the complementary stiffness, [G]'s K_g [G] (32)), the normalized stiffness
    #: Jᵀ K J and K_θ = K_c + Jᵀ K J of [P] (4)
    k_complementary: np.ndarray
    k_x_bar: np.ndarray
    k_theta: np.ndarray
    #: τ = Jᵀ F [P] (3)
    tau: np.ndarray
    #: (v) primer adapter of [P] (10) and the joint rotation Δθ
    h_theta: float
    delta_theta: np.ndarray
    #: K_θ Δθ − Jᵀ F before the tuning (its first entry is zero by construction)
    residual: np.ndarray
    #: [P] Sec. 4: tuners λ, tuned joint stiffness K_θT and the torques [P] (11) K_θT Δθ
    tuners: np.ndarray
    k_theta_tuned: np.ndarray
    torque: np.ndarray


def _link_stiffness_matrix(k_x) -> np.ndarray:
    K = as_stiffness_matrix("k_x", k_x, 3)
    if np.any(K - np.diag(np.diag(K))):
        raise InvalidInputError("k_x must be diagonal, diag(AE/L, 3EI_y/L³, 3EI_z/L³) of [P] (1): "
                                "the bifurcation [P] (5)–(6) uses K11, K22, K33 only")
    if np.any(np.diag(K) <= 0):
        raise InvalidInputError(f"k_x must have positive diagonal stiffnesses; got {np.diag(K)}")
    return K


def _payload(f_y) -> float:
    f_y = real_scalar("f_y", f_y)
    if f_y == 0.0:
        raise UntunableError(
            "f_y = 0: with no payload PROMPT gives h = 0, ΔX = 0 and Δθ = 0, and the tuners "
            "λ_i of [P] Sec. 4 divide by Δθ_i", 0)
    return f_y


def _deflection_steps(K: np.ndarray, f_y: float):
    """Steps (i)–(iv) up to the force: ``(pivotal, constraint, h, ΔX, F)``."""
    # (i) bifurcation of [P] (1): column sums [P] (5) and the row of the known force [P] (6)
    pivotal = K.sum(axis=0)
    constraint = K[1].copy()
    # (ii) primer adapter [P] (7) = the HPV theorem's h with d = F_y
    try:
        delta_x, h = primer_value(pivotal, constraint, d=f_y)
    except ZeroAdapterDenominatorError as exc:
        raise EqualStiffnessError(
            f"K11 = K22 ({K[0, 0]:.6g} N/m): the primer adapter h = F_y / (K22 (K11/K22 − 1)) "
            "of [P] (7) is undefined", exc.denominator) from None
    # (iii) ΔX = r h; (iv) F = K ΔX = [K11 δx, F_y, K33 δz]
    force = K @ delta_x
    force[1] = f_y  # exact by construction (K22 δy = F_y); remove the rounding
    return pivotal, constraint, h, delta_x, force


def _rotation_step(k_theta: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, float]:
    """Step (v): the first row [P] (10) of [P] (9) by the theorem with ``b = (Jᵀ F)_1`` known."""
    try:
        delta_theta, h_theta = primer_value(k_theta[0], b=tau[0])
    except ZeroCoefficientError as exc:
        raise ZeroCoefficientError(
            f"K_θ1{exc.index + 1} = {exc.value!r}: step (v) divides by the first-row entries "
            "K_θ12 and K_θ13 of the joint stiffness ([P] (10))", exc.index, exc.value) from None
    return delta_theta, h_theta


def prompt_procedure(robot: Robot, theta, k_x, f_y: float) -> PromptResult:
    """Run steps (i)–(v) of [P] Sec. 3 and the tuning of [P] Sec. 4 (see the module docstring).

    Parameters
    ----------
    robot:
        A 3-joint arm, two links and a wrist: :func:`wrist_arm` (the paper's arm, any lengths).
    theta:
        Joint angles (θ1, θ2[, θ3]) in rad; θ3 (the wrist) defaults to 0 and does not change J.
    k_x:
        The [P] (1) stiffness: a length-3 vector (its diagonal) or a diagonal 3×3 matrix, e.g.
        :func:`link_stiffness`. Entries in task order (x, y, φ).
    f_y:
        The known payload F_y (N), the right-hand side of the constraint [P] (6).

    Raises
    ------
    EqualStiffnessError
        ``K11 = K22`` ([P] (7)).
    ZeroCoefficientError
        A first-row entry of ``K_θ`` that the theorem divides by is zero ([P] (10)).
    UntunableError
        A joint rotation ``Δθ_i`` is zero ([P] Sec. 4), e.g. ``F_y = 0``.
    """
    robot = _check_arm(robot)
    theta = wrist_coordinates(theta)
    K = _link_stiffness_matrix(k_x)
    f_y = _payload(f_y)
    pivotal, constraint, h, delta_x, force = _deflection_steps(K, f_y)
    J, dJ = task_kinematics(robot, theta)
    k_c = geometric_stiffness_from(dJ, force)               # [P] (8): K_c[:, k] = (∂J/∂θ_k)ᵀ F
    k_x_bar = joint_stiffness_from(J, K, k_c, "ct")          # Jᵀ K J
    k_theta = joint_stiffness_from(J, K, k_c, "cct")         # [P] (4) = the inverse of [G] (32)
    tau = J.T @ force                                        # [P] (3)
    delta_theta, h_theta = _rotation_step(k_theta, tau)
    residual = k_theta @ delta_theta - tau
    tuners = tuning_multipliers(k_theta, delta_theta, tau)
    k_theta_tuned = k_theta - np.diag(tuners)
    return PromptResult(
        theta=theta, k_x=K, f_y=f_y, pivotal=pivotal, constraint=constraint, h=h,
        delta_x=delta_x, force=force, f_v=float(force.sum()), J=J, dJ=dJ, k_complementary=k_c,
        k_x_bar=k_x_bar, k_theta=k_theta, tau=tau, h_theta=h_theta, delta_theta=delta_theta,
        residual=residual, tuners=tuners, k_theta_tuned=k_theta_tuned,
        torque=k_theta_tuned @ delta_theta,
    )


# -- the honest comparison ----------------------------------------------------------------------

@dataclass(frozen=True)
class PromptComparison:
    """PROMPT beside the direct solve of the same physics (payload F_y only)."""

    prompt: PromptResult
    #: the physical load [0, F_y, 0] and the direct solve ΔX = K⁻¹ F of [P] (1)
    force_physical: np.ndarray
    delta_x_direct: np.ndarray
    #: CCT-consistent joint stiffness Jᵀ K J + K_g(F) and Δθ solving [P] (9) with it
    k_theta_cct: np.ndarray
    delta_theta_cct: np.ndarray
    #: the unique solution of [P] (9) with PROMPT's own K_θ and F (isolates step (v))
    delta_theta_prompt_solve: np.ndarray

    @property
    def deflection_error(self) -> np.ndarray:
        """``ΔX_PROMPT − ΔX_direct`` (m, m, rad)."""
        return self.prompt.delta_x - self.delta_x_direct

    @property
    def force_error(self) -> np.ndarray:
        """``F_PROMPT − [0, F_y, 0]`` (N, N, N·m)."""
        return self.prompt.force - self.force_physical

    @property
    def rotation_error(self) -> np.ndarray:
        """``Δθ_PROMPT − Δθ_CCT`` (rad)."""
        return self.prompt.delta_theta - self.delta_theta_cct

    @property
    def relative_force_error(self) -> float:
        """``‖F_PROMPT − F‖ / |F_y|``."""
        return float(np.linalg.norm(self.force_error) / abs(self.prompt.f_y))

    @property
    def relative_rotation_error(self) -> float:
        """``‖Δθ_PROMPT − Δθ_CCT‖ / ‖Δθ_CCT‖``."""
        return float(np.linalg.norm(self.rotation_error) / np.linalg.norm(self.delta_theta_cct))

    @property
    def relative_solve_error(self) -> float:
        """``‖Δθ_solve − Δθ_CCT‖ / ‖Δθ_CCT‖`` with Δθ_solve the exact solution of [P] (9) on
        PROMPT's own ``K_θ`` and ``F``: what remains once step (v)'s particular solution is
        replaced."""
        diff = self.delta_theta_prompt_solve - self.delta_theta_cct
        return float(np.linalg.norm(diff) / np.linalg.norm(self.delta_theta_cct))

    @property
    def tuned_min_eigenvalue(self) -> float:
        """The smallest eigenvalue of the symmetric part of ``K_θT`` (N·m/rad); negative means
        the tuned joint stiffness is not positive definite."""
        T = self.prompt.k_theta_tuned
        return float(np.linalg.eigvalsh(symmetric_part(T))[0])

    def summary(self) -> dict:
        """The figures of one comparison row, as plain floats."""
        p = self.prompt
        return {
            "theta1": float(p.theta[0]), "theta2": float(p.theta[1]),
            "h": p.h,
            "dx_prompt": float(p.delta_x[0]), "dy_prompt": float(p.delta_x[1]),
            "dphi_prompt": float(p.delta_x[2]), "dy_direct": float(self.delta_x_direct[1]),
            "Fx_prompt": float(p.force[0]), "Fz_prompt": float(p.force[2]),
            "relative_force_error": self.relative_force_error,
            "dtheta_prompt": p.delta_theta.tolist(), "dtheta_cct": self.delta_theta_cct.tolist(),
            "dtheta_solve": self.delta_theta_prompt_solve.tolist(),
            "relative_rotation_error": self.relative_rotation_error,
            "relative_solve_error": self.relative_solve_error,
            "tuned_min_eigenvalue": self.tuned_min_eigenvalue,
        }


def compare_prompt(robot: Robot, theta, k_x, f_y: float, *,
                   max_condition: float = MAX_CONDITION) -> PromptComparison:
    """PROMPT against the direct solve of the same link stiffness and the physical load.

    The physical load is the payload alone, ``F = [0, F_y, 0]`` (F_x = F_z = 0). Then

    - deflection: the direct solve of [P] (1), ``ΔX = K⁻¹ F = [0, F_y/K22, 0]``;
    - joint rotation: [P] (9) ``Jᵀ F = K_θ Δθ`` with the CCT-consistent joint stiffness
      ``K_θ = Jᵀ K J + K_g(F)`` (the inverse of [G] (32); [P] (4) with ``K_c`` evaluated at the
      physical ``F``), solved as a linear system with Pinocchio's ``J`` and ``∂J/∂θ``.

    Also recorded: the unique solution of [P] (9) with PROMPT's own ``K_θ`` and ``F``, which
    separates the effect of step (v) (one particular solution of one row) from that of the force.
    Both joint stiffnesses are screened: :class:`~stiffness_pin.errors.SingularConfigurationError`
    when one's condition number exceeds ``max_condition`` (a real number ≥ 1, ``inf`` allowed).
    Arguments as :func:`prompt_procedure`.
    """
    max_condition = check_max_condition(max_condition)
    result = prompt_procedure(robot, theta, k_x, f_y)
    K, J, dJ = result.k_x, result.J, result.dJ
    force = np.array([0.0, result.f_y, 0.0])
    delta_x_direct = np.linalg.solve(K, force)   # K is diagonal and positive: exact
    k_theta_cct = joint_stiffness_from(J, K, geometric_stiffness_from(dJ, force), "cct")
    delta_theta_cct = solve_screened(k_theta_cct, J.T @ force,
                                     "the CCT joint stiffness Jᵀ K J + K_g", max_condition)
    delta_theta_solve = solve_screened(result.k_theta, result.tau,
                                       "PROMPT's joint stiffness K_θ", max_condition)
    return PromptComparison(result, force, delta_x_direct, k_theta_cct, delta_theta_cct,
                            delta_theta_solve)


#: joint coordinates (θ1, θ2) of the comparison table (rad): [G] Sec. VI-A's θ0 and two others
DEFAULT_THETA: tuple[tuple[float, float], ...] = ((1.21, -1.09), (0.5, 1.0), (0.3, 2.0))
#: default section: solid round bar Ø 30 mm
DEFAULT_SECTION = ("solid", 0.03)
DEFAULT_FY = PROMPT_FY


def comparison_table(theta: Iterable[Sequence[float]],
                     materials: Iterable[str | Material] = ("steel", "aluminium"), *,
                     section: Section | None = None, f_y: float = DEFAULT_FY,
                     l1: float = L1, l2: float = L2, length: float | None = None,
                     max_condition: float = MAX_CONDITION) -> list[dict]:
    """One :meth:`PromptComparison.summary` row per (material, configuration).

    The arm is :func:`wrist_arm` ``(l1, l2)``; the link stiffness is [P] (1) of ``section`` (default
    solid Ø 30 mm) and each material, with ``L = length`` (default ``l1``, as the factors
    ``AE/l1``, ``3EI/l1³`` of Appendix I). ``theta`` are rows of joint angles (θ1, θ2[, θ3]),
    e.g. :data:`DEFAULT_THETA`; ``max_condition`` as in :func:`compare_prompt`.
    """
    max_condition = check_max_condition(max_condition)
    section = solid_circular_section(DEFAULT_SECTION[1]) if section is None else section
    L = l1 if length is None else length
    rows_theta = [tuple(c) for c in theta]
    robot = wrist_arm(l1, l2)
    rows = []
    for mat in materials:
        mat = mat if isinstance(mat, Material) else material(mat)
        K = link_stiffness(section, mat, L)
        for point in rows_theta:
            row = compare_prompt(robot, point, K, f_y, max_condition=max_condition).summary()
            rows.append({"material": mat.name, **row})
    return rows


def format_comparison_table(rows: Sequence[dict]) -> str:
    """A Markdown table of :func:`comparison_table` rows (lengths in µm, angles in µrad).

    The direct solve has ``δx = δφ = 0`` and ``F_x = F_z = 0``; "rel. Δθ" is
    ``‖Δθ − Δθ_CCT‖ / ‖Δθ_CCT‖`` for PROMPT's step (v) and for [P] (9) solved exactly with PROMPT's
    ``K_θ`` and ``F``; the last column is the smallest eigenvalue of the tuned ``K_θT``.
    """
    lines = ["| material | θ1, θ2 (rad) | δx (µm), δφ (µrad) PROMPT | δy PROMPT / direct (µm) "
             "| F_x (N), F_z (N·m) PROMPT | Δθ PROMPT (µrad) | Δθ CCT (µrad) "
             "| rel. Δθ PROMPT | rel. Δθ (9) solved | min eig K_θT (N·m/rad) |",
             "|" + "---|" * 10]
    for r in rows:
        dp = ", ".join(f"{1e6 * v:.4g}" for v in r["dtheta_prompt"])
        dc = ", ".join(f"{1e6 * v:.4g}" for v in r["dtheta_cct"])
        lines.append(
            f"| {r['material']} | {r['theta1']:g}, {r['theta2']:g} "
            f"| {1e6 * r['dx_prompt']:.4g}, {1e6 * r['dphi_prompt']:.4g} "
            f"| {1e6 * r['dy_prompt']:.5g} / {1e6 * r['dy_direct']:.5g} "
            f"| {r['Fx_prompt']:.4g}, {r['Fz_prompt']:.4g} "
            f"| {dp} | {dc} | {r['relative_rotation_error']:.3g} "
            f"| {r['relative_solve_error']:.3g} | {r['tuned_min_eigenvalue']:.3g} |")
    return "\n".join(lines)


__all__ = [
    "DEFAULT_FY", "DEFAULT_THETA", "PROMPT_THETA", "DEGENERATE_RTOL", "L1", "L2", "MATERIALS",
    "TASK_ROWS", "DegenerateInputError", "EqualStiffnessError", "Material", "PromptComparison",
    "PromptResult", "Section", "UntunableError", "ZeroAdapterDenominatorError",
    "ZeroCoefficientError", "appendix_jacobian", "appendix_jacobian_derivative",
    "compare_prompt", "comparison_table", "format_comparison_table", "hollow_circular_section",
    "link_stiffness", "material", "parse_section", "primer_ratios", "primer_value",
    "prompt_procedure", "rectangular_section", "solid_circular_section", "task_kinematics",
    "tuning_multipliers", "wrist_arm", "wrist_coordinates", "wrist_arm_urdf", "youngs_modulus",
]
