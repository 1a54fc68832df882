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
from scipy.linalg import lapack as _lapack

from .errors import InvalidInputError, SingularConfigurationError
from .kinematics import (
    SPACE_DIM,
    SPACE_ROWS,
    Frame,
    Space,
    compute_kinematics,
    task_frame,
)
from .robot import Robot
from .validation import as_square_matrix, as_stiffness_matrix, as_vector, check_option

Mapping = Literal["ct", "cct", "ect", "symmetric"]
Singular = Literal["raise", "pinv"]
MAPPINGS = ("ct", "cct", "ect", "symmetric")

#: default largest accepted condition number of J (and of K_θ − K_g when it is inverted)
MAX_CONDITION = 1e8


@dataclass(eq=False)
class StiffnessResult:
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
    #: rcond of the max_condition check, for pinv: the cut-off of small singular values
    rcond: float = 1.0 / MAX_CONDITION
    _compliance: np.ndarray | None = field(default=None, repr=False)
    #: the joint-space matrix A of K = J⁻ᵀ A J⁻¹ (square J, not ECT): for the compliance
    _congruence: np.ndarray | None = field(default=None, repr=False)

    @property
    def finite(self) -> bool:
        return self.K is not None

    def _require_K(self) -> np.ndarray:
        if self.K is None:
            raise InvalidInputError(self.note)
        return self.K

    @cached_property
    def compliance(self) -> np.ndarray:
        """``C = K⁻¹`` (m×m), the map from a wrench increment to the tip twist increment."""
        if self._compliance is not None:
            return self._compliance
        K = self._require_K()
        if self._congruence is not None and not self.pseudo_inverse:
            # square J, no ECT term: C = J A⁻¹ Jᵀ is conditioned like A, while inverting
            # K = J⁻ᵀ A J⁻¹ would square the conditioning of J
            return self.J @ np.linalg.solve(self._congruence, self.J.T)
        if self.pseudo_inverse:
            return np.linalg.pinv(K, rcond=self.rcond)
        return np.linalg.solve(K, np.eye(K.shape[0]))

    @cached_property
    def condition_number(self) -> float:
        """The 2-norm condition number of the task Jacobian ``J`` (ratio of singular values)."""
        return condition_number(self.J)

    @cached_property
    def symmetric(self) -> np.ndarray:
        """``½ (K + Kᵀ)``."""
        K = self._require_K()
        return 0.5 * (K + K.T)

    @cached_property
    def skew(self) -> np.ndarray:
        """``½ (K − Kᵀ)``: for CCT on SE(3) fixed by the wrench, (44)–(47)."""
        K = self._require_K()
        return 0.5 * (K - K.T)

    @cached_property
    def translational_block(self) -> np.ndarray:
        """The force/displacement block: ``K[:3, :3]`` on se3, all of ``K`` otherwise."""
        K = self._require_K()
        return K[:3, :3] if self.space == "se3" else K

    @cached_property
    def _principal(self) -> tuple[np.ndarray, np.ndarray]:
        B = self.translational_block
        w, V = np.linalg.eigh(0.5 * (B + B.T))
        return w, V

    @property
    def principal_stiffnesses(self) -> np.ndarray:
        """Eigenvalues (ascending) of the symmetric part of :attr:`translational_block`."""
        return self._principal[0]

    @property
    def principal_directions(self) -> np.ndarray:
        """Unit eigenvectors as columns, matching :attr:`principal_stiffnesses`."""
        return self._principal[1]


def condition_number(A: np.ndarray) -> float:
    """The 2-norm condition number ``σ_max / σ_min`` (``inf`` when singular)."""
    s = np.linalg.svd(A, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def _factor(A: np.ndarray, B: np.ndarray, what: str, max_condition: float, raise_: bool):
    """Solve ``A X = B`` by LU and screen ``A`` with LAPACK's 1-norm condition estimate.

    Returns ``(lu, piv, X)`` or ``None`` when ``A`` is too ill-conditioned and ``raise_`` is
    false. The estimate (dgecon) is within a factor of the size of the exact 1-norm value, which
    is itself within that factor of the 2-norm one; the error reports the exact 2-norm value.
    """
    lu, piv, X, info = _lapack.dgesv(A, B)
    rc = _lapack.dgecon(lu, _lapack.dlange("1", A))[0] if info == 0 else 0.0
    if rc * max_condition >= 1.0:
        return lu, piv, X
    if raise_:
        cond = condition_number(A)
        raise SingularConfigurationError(
            f"{what} is singular or ill-conditioned (condition number {cond:.3g}, limit "
            f"max_condition={max_condition:.3g}); pass singular='pinv' to use pseudo-inverses",
            cond, max_condition)
    return None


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


def geometric_stiffness_from(dJ: np.ndarray, F: np.ndarray) -> np.ndarray:
    """The functional form of (32) on arrays: ``K_g[j, k] = Σ_r dJ[r, j, k] F[r]``."""
    m, n, _ = dJ.shape
    return (F @ dJ.reshape(m, n * n)).reshape(n, n)


def _zeros(n: int) -> np.ndarray:
    return np.zeros((n, n))


_IDENTITIES = {k: np.eye(k) for k in range(1, 13)}


def _identity(n: int) -> np.ndarray:
    # dgesv copies its right-hand side, so sharing these read-only identities is safe
    return _IDENTITIES[n] if n in _IDENTITIES else np.eye(n)


def cartesian_stiffness(robot: Robot, q, k_theta, wrench=None, *, mapping: Mapping = "cct",
                        frame: Frame = "body", space: Space = "se3", c=None, S=None,
                        max_condition: float = MAX_CONDITION,
                        singular: Singular = "raise") -> StiffnessResult:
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
    """
    if mapping not in MAPPINGS:
        check_option("mapping", mapping, MAPPINGS)
    if singular not in ("raise", "pinv"):
        check_option("singular", singular, ("raise", "pinv"))
    tf = task_frame(frame, space)
    q = robot.check_configuration(q)
    n, m = robot.nv, SPACE_DIM[space]
    Kt = as_stiffness_matrix("k_theta", k_theta, n)
    F = _task_wrench(wrench, m)
    cv, Sm = mapping_parameters(mapping, c, S, n, m)
    need_hessian = (mapping == "cct" or mapping == "ect") and F.any()
    J, dJ = compute_kinematics(robot, q, tf, hessian=need_hessian)
    if m < 6:  # Pinocchio hands out fresh arrays: only the task rows need copying
        J = J[:m].copy()
        dJ = None if dJ is None else dJ[:m].copy()
    Kg = geometric_stiffness_from(dJ, F) if dJ is not None else _zeros(n)
    return stiffness_from_arrays(J, Kt, Kg, F, mapping=mapping, c=cv, S=Sm, frame=tf,
                                 space=space, q=q, max_condition=max_condition,
                                 singular=singular, dJ=dJ)


def stiffness_from_arrays(J: np.ndarray, k_theta: np.ndarray, k_g: np.ndarray, F: np.ndarray,
                          *, mapping: str = "cct", c=None, S=None, frame: str = "body",
                          space: str = "se3", q=None, max_condition: float = MAX_CONDITION,
                          singular: str = "raise", dJ=None) -> StiffnessResult:
    """The array core of :func:`cartesian_stiffness` (no robot, no validation of shapes).

    Every matrix that is inverted (``Jᵀ`` when square; ``K_θ − K_g`` and the compliance ``C``
    in the compliance form) is screened against ``max_condition``.
    """
    m, n = J.shape
    if mapping == "ct":
        A = k_theta
    elif mapping == "symmetric":
        A = k_theta + S
    else:
        A = k_theta - k_g
    raise_ = singular == "raise"
    rcond = 1.0 / max_condition
    K: np.ndarray | None = None
    C = None
    note = ""
    pinv = False
    if m == n:
        # K = J⁻ᵀ A J⁻¹: X = J⁻ᵀ A, then Kᵀ = J⁻ᵀ Xᵀ. A second dgesv rather than dgetrs on the
        # kept factors: OpenBLAS threads the small dgetrs, which stalls when the other core is busy
        fac = _factor(J.T, A, "the Jacobian", max_condition, raise_)
        if fac is None:
            pinv = True
            Jp = np.linalg.pinv(J, rcond=rcond)
            K = Jp.T @ A @ Jp
        else:
            K = _lapack.dgesv(J.T, fac[2].T)[2].T
    else:
        fac = _factor(A, J.T, "K_θ − K_g (compliance form)", max_condition, raise_)
        if fac is None:
            pinv = True
            C = J @ np.linalg.pinv(A, rcond=rcond) @ J.T
        else:
            C = J @ fac[2]
        if n < m:
            note = (f"the arm has {n} joints for {m} task coordinates: no finite Cartesian "
                    "stiffness in every direction; only the compliance is defined "
                    "(choose a smaller space, e.g. 'translation' or 'planar')")
        else:
            fac = None if pinv else _factor(C, _identity(m), "the Cartesian compliance J A⁻¹ Jᵀ",
                                            max_condition, raise_)
            if fac is None:
                pinv = True
                K = np.linalg.pinv(C, rcond=rcond)
            else:
                K = fac[2]
    if K is not None and mapping == "ect":
        K = K - np.outer(c, F)
        C = None
    return StiffnessResult(K=K, J=J, k_theta=k_theta, k_g=k_g, wrench=F, mapping=mapping,
                           frame=frame, space=space, q=q, c=c, S=S, note=note,
                           pseudo_inverse=pinv, dJ=dJ, rcond=rcond, _compliance=C,
                           _congruence=A if m == n and mapping != "ect" else None)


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
    if mapping == "ct":
        return J.T @ Kc @ J
    if mapping == "symmetric":
        return J.T @ Kc @ J - Sm
    Kg = geometric_stiffness_from(dJ6[rows], F)
    if mapping == "ect":
        Kc = Kc + np.outer(cv, F)
    return J.T @ Kc @ J + Kg


def deflection(result: StiffnessResult, wrench) -> np.ndarray:
    """The small tip twist ``δx = C δF`` that the stiffness gives under ``wrench``.

    ``C = K⁻¹`` is ``result.compliance``; the twist is ``[δp; δθ]`` (m, rad) in the result's
    frame, or the task displacement on translation/planar.
    """
    F = as_vector("wrench", wrench, result.compliance.shape[0])
    return result.compliance @ F
