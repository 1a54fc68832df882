"""Screw decomposition of a 6×6 spatial stiffness: eigenscrews and the centre of stiffness.

Twists ``t = [v; ω]`` (the velocity ``v`` of the reference point, the angular velocity ``ω``)
and wrenches ``w = [f; m]`` (the moment ``m`` about the reference point), linear first as
everywhere in the package; ``w = K t``. [G] names this analysis in Sec. VIII
(item 3); the formulation is Patterson & Lipkin's (eigenscrews with respect to the Klein form),
Loncaric's and Huang & Schimmels' normal forms, and Angeles' centre of stiffness.

- The Klein form ``Γ = [[0, I], [I, 0]]`` (our order) pairs a twist with a wrench: ``wᵀ t`` is
  the power, and ``Γ t`` is the wrench on the same screw axis and pitch as ``t``.
- **Eigenscrews**: ``K t = λ Γ t``. The wrench ``K t`` lies on the screw of the twist ``t``; ``λ``
  is the force per unit rotation along that screw (N/rad), with the sign of the pitch. For a
  symmetric positive-definite ``K`` with Cholesky factor ``K = L Lᵀ`` this is the symmetric
  eigenproblem ``(Lᵀ Γ L) y = λ y``, ``t = Γ L y / λ``: six real ``λ``, three of each sign.
  Pitch ``h = ω·v / ω·ω`` (m/rad); the axis has direction ``ω/|ω|`` and passes through
  ``r = ω × v / |ω|²``, its point nearest the reference point. Along the screw the rotational
  stiffness is ``λ h`` (N·m/rad) and the translational ``λ / h`` (N/m), both positive.
- **Change of reference point** to ``r`` (same axes): ``t' = X t``, ``X = [[I, −[r]], [0, I]]``,
  ``w' = X⁻ᵀ w``, so ``K' = X⁻ᵀ K X⁻¹``. ``Xᵀ Γ X = Γ``: eigen-stiffnesses, pitches and axes are
  invariant.
- **Centre of stiffness**: the reference point where the coupling block ``K'_tr = K_tt [r] + K_tr``
  is symmetric, ``(tr K_tt I − K_tt) r = −2 b`` with ``[b] = skew(K_tr)``; unique for a positive
  definite ``K_tt``.

A non-symmetric ``K`` (CCT under load) is decomposed through its symmetric part; its skew part is
returned beside (for CCT on SE(3) it is fixed by the wrench, [G] (44)–(47)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import InvalidInputError
from .properties import ORDER_PERMUTATION
from .quantities import (
    direction_signs,
    is_positive_definite,
    is_symmetric_matrix,
    skew_part,
    symmetric_part,
)
from .validation import as_square_matrix, as_vector

#: the Klein form ``Γ = [[0, I], [I, 0]]`` in the ``[v; ω]`` / ``[f; m]`` order: as a matrix it
#: is the order permutation of :func:`stiffness_pin.properties.reorder` (one home)
KLEIN_FORM = ORDER_PERMUTATION


def _spatial_stiffness(K, name: str = "K") -> tuple[np.ndarray, np.ndarray, str]:
    """The symmetric part of a 6×6 stiffness, its skew part and the note on the asymmetry."""
    arr = np.asarray(K, dtype=float) if not isinstance(K, np.ndarray) else K
    if arr.shape != (6, 6):
        raise InvalidInputError(
            f"{name} must be a (6, 6) spatial stiffness ([v; ω] → [f; m], space 'se3'); got shape "
            f"{arr.shape}")
    Km = as_square_matrix(name, arr, 6)
    S, W = symmetric_part(Km), skew_part(Km)
    ratio = float(np.linalg.norm(W) / max(np.linalg.norm(Km), np.finfo(float).tiny))
    note = "" if is_symmetric_matrix(Km) else (
        f"{name} is not symmetric (‖skew‖/‖{name}‖ = {ratio:.3g}): decomposed is its symmetric "
        "part ½(K + Kᵀ); the skew part ½(K − Kᵀ) is reported separately (for CCT on SE(3) it is "
        "fixed by the wrench, [G] (44)–(47))")
    return S, W, note


def _require_positive_definite(S: np.ndarray, name: str) -> None:
    """:class:`InvalidInputError` unless the symmetric ``S`` passes the package's one
    positive-definiteness test (:func:`stiffness_pin.quantities.is_positive_definite`)."""
    if not is_positive_definite(S):
        w = np.linalg.eigvalsh(S)
        raise InvalidInputError(
            f"the symmetric part of {name} is not positive definite (eigenvalues from "
            f"{w[0]:.4g} to {w[-1]:.4g}): no eigenscrew decomposition")


@dataclass(frozen=True)
class Eigenscrews:
    """The eigenscrews ``K t = λ Γ t`` of a spatial stiffness (its symmetric part), in ascending
    ``λ``; points and directions in the frame of ``K`` (points relative to its reference point).
    """

    stiffness: np.ndarray  # (6,) λ (N/rad): force per unit rotation, the sign of the pitch
    pitch: np.ndarray  # (6,) h = ω·v / ω·ω (m/rad)
    direction: np.ndarray  # (6, 3) unit ω (largest component positive)
    point: np.ndarray  # (6, 3) r = ω × v / |ω|², the axis point nearest the reference point
    twists: np.ndarray  # (6, 6) columns t_i = [v; ω], |ω| = 1
    skew: np.ndarray  # (6, 6) ½(K − Kᵀ), not part of the decomposition
    note: str = ""  # why the skew part was set aside ("" when K is symmetric)

    @property
    def rotational_stiffness(self) -> np.ndarray:
        """``λ h`` (N·m/rad): moment per unit rotation about each eigenscrew axis."""
        return self.stiffness * self.pitch

    @property
    def translational_stiffness(self) -> np.ndarray:
        """``λ / h`` (N/m): force per unit translation along each eigenscrew axis."""
        return self.stiffness / self.pitch


def eigenscrews(K) -> Eigenscrews:
    """The eigenscrews of the 6×6 stiffness ``K`` (``[v; ω]`` → ``[f; m]``): ``K t = λ Γ t``,
    ``Γ = [[0, I], [I, 0]]`` (see the module). A non-symmetric ``K`` is decomposed through its
    symmetric part (``note`` says so, ``skew`` holds the rest); a symmetric part that is not
    positive definite raises :class:`~stiffness_pin.errors.InvalidInputError`."""
    S, W, note = _spatial_stiffness(K)
    _require_positive_definite(S, "K")
    L = np.linalg.cholesky(S)  # the factor itself: the change of variables y = Lᵀ t
    lam, Y = np.linalg.eigh(L.T @ KLEIN_FORM @ L)
    T = KLEIN_FORM @ L @ Y / lam  # K t = L y = λ Γ t
    v, w = T[:3].T, T[3:].T
    scale = np.linalg.norm(w, axis=1)
    v, w = v / scale[:, None], w / scale[:, None]
    sign = direction_signs(w)  # each ω with its largest component positive
    v, w = v * sign[:, None], w * sign[:, None]
    pitch = np.einsum("ij,ij->i", w, v)
    point = np.cross(w, v)
    return Eigenscrews(stiffness=lam, pitch=pitch, direction=w, point=point,
                       twists=np.vstack([v.T, w.T]), skew=W, note=note)


def change_reference_point(K, r) -> np.ndarray:
    """``K' = X⁻ᵀ K X⁻¹``, the stiffness referred to the point ``r`` (m, in the axes of ``K``,
    relative to its current reference point): ``X = [[I, −[r]], [0, I]]`` maps twists (the velocity
    of the new point ``v' = v − r × ω``), ``X⁻ᵀ`` wrenches (``m' = m − r × f``). Any 6×6 ``K``,
    symmetric or not."""
    arr = np.asarray(K, dtype=float)
    if arr.shape != (6, 6):
        raise InvalidInputError(f"K must be a (6, 6) spatial stiffness; got shape {arr.shape}")
    Km = as_square_matrix("K", arr, 6)
    X_inv = np.eye(6)
    X_inv[:3, 3:] = pin.skew(as_vector("r", r, 3))
    return X_inv.T @ Km @ X_inv


@dataclass(frozen=True)
class CenterOfStiffness:
    """The centre of stiffness of a spatial stiffness (its symmetric part) and the principal
    axes there; every vector in the axes of ``K``, the point relative to its reference point."""

    point: np.ndarray  # (3,) m: the reference point that makes the coupling block symmetric
    K: np.ndarray  # (6, 6) the symmetric part referred to ``point``
    translational_stiffnesses: np.ndarray  # (3,) N/m, eigenvalues of K_tt (any point)
    translational_axes: np.ndarray  # (3, 3) columns
    rotational_stiffnesses: np.ndarray  # (3,) N·m/rad, eigenvalues of K_rr at the centre
    rotational_axes: np.ndarray  # (3, 3) columns
    coupling: np.ndarray  # (3,) N/rad, eigenvalues of the (symmetric) coupling block there
    coupling_axes: np.ndarray  # (3, 3) columns
    skew: np.ndarray  # (6, 6) ½(K − Kᵀ) referred to ``point``
    note: str = ""


def center_of_stiffness(K) -> CenterOfStiffness:
    """The point ``r`` where the coupling block of (the symmetric part of) ``K`` is symmetric:
    ``(tr K_tt I − K_tt) r = −2 b``, ``[b] = skew(K_tr)`` (module docstring), with the principal
    axes there (eigenvectors of ``K_tt``, of ``K_rr`` and of the coupling block at ``r``).
    Needs a positive-definite symmetric part (else
    :class:`~stiffness_pin.errors.InvalidInputError`)."""
    S, W, note = _spatial_stiffness(K)
    _require_positive_definite(S, "K")
    A, B = S[:3, :3], S[:3, 3:]
    b = 2.0 * pin.unSkew(B)  # 2 vec(skew B)
    r = np.linalg.solve(np.trace(A) * np.eye(3) - A, -b)
    Kc, Wc = change_reference_point(S, r), change_reference_point(W, r)
    kt, Ut = np.linalg.eigh(Kc[:3, :3])
    kr, Ur = np.linalg.eigh(Kc[3:, 3:])
    kc, Uc = np.linalg.eigh(symmetric_part(Kc[:3, 3:]))
    return CenterOfStiffness(point=r, K=Kc, translational_stiffnesses=kt, translational_axes=Ut,
                             rotational_stiffnesses=kr, rotational_axes=Ur, coupling=kc,
                             coupling_axes=Uc, skew=Wc, note=note)
