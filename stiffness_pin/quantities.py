"""Quantities derived from a Cartesian stiffness, one matrix ``(m, m)`` or a stack ``(N, m, m)``.

The single-configuration and the batched results share them (:class:`StiffnessQuantities`), so
the symmetric and skew parts, the translational block and the principal stiffnesses have one home.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .errors import InvalidInputError


def symmetric_part(K: np.ndarray) -> np.ndarray:
    """``½ (K + Kᵀ)`` of each matrix."""
    return 0.5 * (K + np.swapaxes(K, -1, -2))


def skew_part(K: np.ndarray) -> np.ndarray:
    """``½ (K − Kᵀ)`` of each matrix: for CCT on SE(3) fixed by the wrench, (44)–(47)."""
    return 0.5 * (K - np.swapaxes(K, -1, -2))


def principal_axes(B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ascending eigenvalues and unit eigenvectors (columns) of the symmetric part of ``B``;
    matrices of a stack that are not finite (masked rows) give NaN."""
    S = symmetric_part(B)
    if S.ndim == 2:
        return np.linalg.eigh(S)
    w = np.full(S.shape[:-1], np.nan)
    V = np.full(S.shape, np.nan)
    ok = np.isfinite(S).all(axis=(-2, -1))
    if ok.any():
        w[ok], V[ok] = np.linalg.eigh(S[ok])
    return w, V


class StiffnessQuantities:
    """Derived quantities of a result with fields ``K`` (``None`` when the arm has fewer joints
    than task rows; ``note`` says why), ``space`` and ``max_condition``; computed on first use."""

    K: np.ndarray | None
    space: str
    note: str
    max_condition: float

    @property
    def finite(self) -> bool:
        """False when the arm has fewer joints than task rows: then ``K`` is ``None``."""
        return self.K is not None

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
        """``½ (K − Kᵀ)``: for CCT on SE(3) fixed by the wrench, (44)–(47)."""
        return skew_part(self.require_stiffness())

    @cached_property
    def translational_block(self) -> np.ndarray:
        """The force/displacement block: ``K[:3, :3]`` on se3, all of ``K`` otherwise."""
        K = self.require_stiffness()
        return K[..., :3, :3] if self.space == "se3" else K

    @cached_property
    def principal(self) -> tuple[np.ndarray, np.ndarray]:
        """``(stiffnesses, directions)`` of :attr:`translational_block` (see
        :func:`principal_axes`)."""
        return principal_axes(self.translational_block)

    @property
    def principal_stiffnesses(self) -> np.ndarray:
        """Eigenvalues (ascending) of the symmetric part of :attr:`translational_block`."""
        return self.principal[0]

    @property
    def principal_directions(self) -> np.ndarray:
        """Unit eigenvectors as columns, matching :attr:`principal_stiffnesses`."""
        return self.principal[1]
