"""Quantities derived from a Cartesian stiffness, one matrix ``(m, m)`` or a stack ``(N, m, m)``.

The single-configuration and the batched results share them (:class:`StiffnessQuantities`), so
the symmetric and skew parts, the translational block and the principal stiffnesses have one home.

Two principal translational stiffnesses are defined:

- **force only** (:attr:`~StiffnessQuantities.principal_stiffnesses`): a force on the tool leaves
  the tip free to rotate, so the stiffness it meets is ``(C_tt)⁻¹``, the inverse of the
  translational block of the compliance ``C = K⁻¹`` (``δp = C_tt f`` for a pure force ``f``);
  the eigenvalues of its symmetric part, each ``k_i = |f|/|δp|`` for a force along its direction;
- **rotations held** (:attr:`~StiffnessQuantities.principal_stiffnesses_rotations_held`): the
  eigenvalues of the symmetric part of ``K_tt = K[:3, :3]``, the force per unit translation when
  the tip's rotations are held fixed; stiffer, ``K_tt − (C_tt)⁻¹ = K_tr K_rr⁻¹ K_rt ⪰ 0`` for a
  symmetric ``K``.

On the translation and planar spaces ``C_tt = C`` and the two coincide.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

# The one symmetry and positive-definiteness tests are imported by the command line's parsers:
# this module imports no Pinocchio or scipy at import time (``stiffness-pin --help``).
from .errors import InvalidInputError
from .options import SYMMETRY_RTOL


def symmetric_part(K: np.ndarray) -> np.ndarray:
    """``½ (K + Kᵀ)`` of each matrix."""
    return 0.5 * (K + np.swapaxes(K, -1, -2))


def skew_part(K: np.ndarray) -> np.ndarray:
    """``½ (K − Kᵀ)`` of each matrix: for CCT on SE(3) fixed by the wrench, [G] (44)–(47)."""
    return 0.5 * (K - np.swapaxes(K, -1, -2))


def is_symmetric_matrix(K: np.ndarray, rtol: float = SYMMETRY_RTOL) -> bool:
    """``‖K − Kᵀ‖_F ≤ rtol ‖K‖_F`` for a finite square ``K``: the one symmetry test (docs:
    conventions, tolerances)."""
    return bool(np.linalg.norm(K - K.T) <= rtol * np.linalg.norm(K))


def is_positive_definite(K, rtol: float = SYMMETRY_RTOL) -> bool:
    """Whether the square matrix ``K`` is symmetric (:func:`is_symmetric_matrix`) and positive
    definite (a Cholesky factorisation of its symmetric part exists): the one positive-definiteness
    test. ``False`` for a non-finite, non-square or zero ``K``."""
    K = np.asarray(K, dtype=float)
    if K.ndim != 2 or K.shape[0] != K.shape[1] or K.size == 0 or not np.all(np.isfinite(K)):
        return False
    if not np.any(K) or not is_symmetric_matrix(K, rtol):
        return False
    try:
        np.linalg.cholesky(symmetric_part(K))
    except np.linalg.LinAlgError:
        return False
    return True


def direction_signs(d: np.ndarray) -> np.ndarray:
    """``±1`` per vector of ``d`` (its last axis) that makes the vector's largest-magnitude
    component positive: the one sign convention of directions (eigenvectors, screw axes), which
    are defined up to sign. ``+1`` for a zero vector; NaN where the vector is not finite."""
    d = np.asarray(d, dtype=float)
    idx = np.argmax(np.abs(d), axis=-1)
    s = np.sign(np.take_along_axis(d, idx[..., None], axis=-1)[..., 0])
    return np.where(s == 0, 1.0, s)


def orient_directions(d: np.ndarray, axis: int = -1) -> np.ndarray:
    """``d`` with each vector along ``axis`` multiplied by its :func:`direction_signs`."""
    moved = np.moveaxis(np.asarray(d, dtype=float), axis, -1)
    return np.moveaxis(moved * direction_signs(moved)[..., None], -1, axis)


def principal_axes(B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ascending eigenvalues and unit eigenvectors (columns, oriented by
    :func:`direction_signs`) of the symmetric part of ``B``; a matrix that is not finite (a
    masked configuration, alone or in a stack) gives NaN."""
    S = symmetric_part(B)
    if S.ndim == 2:
        if not np.isfinite(S).all():
            return np.full(S.shape[:-1], np.nan), np.full(S.shape, np.nan)
        w, V = np.linalg.eigh(S)
        return w, orient_directions(V, axis=-2)
    w = np.full(S.shape[:-1], np.nan)
    V = np.full(S.shape, np.nan)
    ok = np.isfinite(S).all(axis=(-2, -1))
    if ok.any():
        w[ok], V[ok] = np.linalg.eigh(S[ok])
        V[ok] = orient_directions(V[ok], axis=-2)
    return w, V


#: what a failed inversion of the compliance block names
WHAT_C_TT = "the translational block C_tt of the Cartesian compliance"


def translational_rows(space: str) -> int:
    """Rows of the translational block: 3 on se3 (of 6) and translation, 2 on the planar
    spaces."""
    return 2 if space.startswith("planar") else 3


def force_only_stiffness(C: np.ndarray, space: str, *, max_condition: float,
                         singular: str = "raise") -> np.ndarray:
    """``(C_tt)⁻¹`` of each compliance of a stack (or one matrix): the translational stiffness a
    pure force meets (the tip free to rotate). ``C_tt = C[:3, :3]`` on se3, ``C`` otherwise.

    ``C_tt`` is screened against ``max_condition``; ``singular`` ``"raise"`` raises
    :class:`~stiffness_pin.errors.SingularConfigurationError`, ``"mask"`` gives NaN, ``"pinv"``
    the pseudo-inverse. Matrices of a stack that are not finite (masked rows) give NaN.
    """
    from .congruence import invert_screened  # scipy's LAPACK: not at import (CLI start-up)

    t = translational_rows(space)
    Ctt = C[..., :t, :t]
    single = Ctt.ndim == 2
    stack = Ctt[None] if single else Ctt
    ok = np.isfinite(stack).all(axis=(-2, -1))
    safe = np.where(ok[:, None, None], stack, np.eye(t))
    X, _ = invert_screened(safe, what=WHAT_C_TT, max_condition=max_condition,
                           singular=singular, row_offset=None if single else 0)
    X[~ok] = np.nan
    return X[0] if single else X


class StiffnessQuantities:
    """Derived quantities of a result with fields ``K`` (``None`` when the arm has fewer joints
    than task rows; ``note`` says why), ``space`` and ``max_condition``; computed on first use."""

    K: np.ndarray | None
    space: str
    note: str
    max_condition: float
    compliance: np.ndarray  # C = K⁻¹, defined by each result (conditioned like K_θ − K_g)

    @property
    def finite(self) -> bool:
        """False when no finite stiffness exists: the arm has fewer joints than task rows (``K``
        is ``None``), or one configuration was masked (``singular="mask"``: ``K`` is NaN).
        A stack's masked rows are flagged in ``singular`` instead."""
        if self.K is None:
            return False
        return self.K.ndim > 2 or bool(np.isfinite(self.K).all())

    @property
    def rcond(self) -> float:
        """``1 / max_condition``: for pinv, the cut-off of small singular values."""
        return 1.0 / self.max_condition

    def require_stiffness(self) -> np.ndarray:
        """``K``, or the result's ``note`` as an :class:`InvalidInputError` when there is none."""
        if self.K is None:
            raise InvalidInputError(self.note)
        return self.K

    @cached_property
    def symmetric(self) -> np.ndarray:
        """``½ (K + Kᵀ)``."""
        return symmetric_part(self.require_stiffness())

    @cached_property
    def skew(self) -> np.ndarray:
        """``½ (K − Kᵀ)``: for CCT on SE(3) fixed by the wrench, [G] (44)–(47)."""
        return skew_part(self.require_stiffness())

    @cached_property
    def translational_block(self) -> np.ndarray:
        """The force/displacement block: ``K[:3, :3]`` on se3, all of ``K`` otherwise."""
        K = self.require_stiffness()
        return K[..., :3, :3] if self.space == "se3" else K

    @cached_property
    def force_only_translational_stiffness(self) -> np.ndarray:
        """``(C_tt)⁻¹`` (see :func:`force_only_stiffness`): ``f = (C_tt)⁻¹ δp`` for a pure force,
        the rotations free. Needs only the compliance, so it exists for an arm with fewer joints
        than task rows too, wherever ``C_tt`` is invertible."""
        return force_only_stiffness(self.compliance, self.space, max_condition=self.max_condition,
                                    singular=self._block_policy())

    def _block_policy(self) -> str:
        """The ``singular=`` policy of the call for ``C_tt`` (``pinv``/``mask`` as asked; else
        ``raise`` on one configuration, ``mask`` on stacks)."""
        policy = getattr(self, "policy", "raise")
        if policy in ("pinv", "mask"):
            return policy
        return "raise" if self.compliance.ndim == 2 else "mask"

    @cached_property
    def principal(self) -> tuple[np.ndarray, np.ndarray]:
        """``(stiffnesses, directions)`` of :attr:`force_only_translational_stiffness` (see
        :func:`principal_axes`)."""
        return principal_axes(self.force_only_translational_stiffness)

    @property
    def principal_stiffnesses(self) -> np.ndarray:
        """Force-only principal translational stiffnesses (N/m), ascending: the eigenvalues of the
        symmetric part of ``(C_tt)⁻¹``, ``C_tt`` the translational block of the compliance. A
        force ``f`` along direction ``i`` moves the tip by ``|δp| = |f|/k_i`` (exactly when
        ``C_tt`` is symmetric)."""
        return self.principal[0]

    @property
    def principal_directions(self) -> np.ndarray:
        """Unit eigenvectors as columns (axes of the result's frame), matching
        :attr:`principal_stiffnesses`."""
        return self.principal[1]

    @cached_property
    def principal_rotations_held(self) -> tuple[np.ndarray, np.ndarray]:
        """``(stiffnesses, directions)`` of :attr:`translational_block` (see
        :func:`principal_axes`)."""
        return principal_axes(self.translational_block)

    @property
    def principal_stiffnesses_rotations_held(self) -> np.ndarray:
        """Eigenvalues (ascending) of the symmetric part of :attr:`translational_block`
        ``K[:3, :3]``: the translational stiffness with the tip's rotations held fixed (N/m)."""
        return self.principal_rotations_held[0]

    @property
    def principal_directions_rotations_held(self) -> np.ndarray:
        """Unit eigenvectors as columns, matching :attr:`principal_stiffnesses_rotations_held`."""
        return self.principal_rotations_held[1]
