"""Symmetric positive definite parametrisations shared by the identification fits.

- the Cholesky form ``K = L Lᵀ`` with ``L_ii = exp(θ_i)`` (diagonal first, then the strict lower
  entries row by row): SPD for every real ``θ``, which keeps [G] (92) and the
  full joint-stiffness fit inside the SPD cone;
- the bases of symmetric (upper-triangle entries) and diagonal matrices, in which the linear
  models are written and the standard errors reported;
- the nearest positive definite matrix (Frobenius projection with an eigenvalue floor).
"""

from __future__ import annotations

import numpy as np

from ..quantities import symmetric_part

#: smallest eigenvalue of an identified K_pd relative to its largest (boundary optima of (92))
EIGENVALUE_FLOOR = 1e-10


def sym_index(d: int) -> tuple[np.ndarray, np.ndarray]:
    """The upper-triangle entries ``(i, j)``, ``i ≤ j``, in the order of :func:`sym_basis`."""
    return np.triu_indices(d)


def sym_basis(d: int) -> np.ndarray:
    """(p, d, d) basis of symmetric matrices, one per upper-triangle entry ``(i, j)``."""
    iu, ju = sym_index(d)
    E = np.zeros((iu.size, d, d))
    E[np.arange(iu.size), iu, ju] = 1.0
    E[np.arange(iu.size), ju, iu] = 1.0
    return E


def diag_basis(d: int) -> np.ndarray:
    """(d, d, d) basis of diagonal matrices."""
    E = np.zeros((d, d, d))
    E[np.arange(d), np.arange(d), np.arange(d)] = 1.0
    return E


def symmetric_from_entries(values: np.ndarray, d: int) -> np.ndarray:
    """The symmetric (d, d) matrix whose upper-triangle entries (:func:`sym_index`) are
    ``values``."""
    S = np.zeros((d, d))
    iu, ju = sym_index(d)
    S[iu, ju] = S[ju, iu] = values
    return S


def chol_params(K: np.ndarray) -> np.ndarray:
    """θ of an SPD ``K = L Lᵀ``: ``log L_ii`` then the strict lower entries (row-major)."""
    L = np.linalg.cholesky(K)
    il = np.tril_indices(K.shape[0], -1)
    return np.concatenate([np.log(np.diag(L)), L[il]])


def chol_factor(theta: np.ndarray, d: int) -> np.ndarray:
    """The lower-triangular ``L`` of θ: ``L_ii = exp(θ_i)``, then the strict lower entries."""
    L = np.zeros((d, d))
    L[np.diag_indices(d)] = np.exp(theta[:d])
    L[np.tril_indices(d, -1)] = theta[d:]
    return L


def chol_matrix(theta: np.ndarray, d: int) -> np.ndarray:
    """``K = L Lᵀ`` of θ (SPD by construction)."""
    L = chol_factor(theta, d)
    return L @ L.T


def _chol_dL(theta: np.ndarray, d: int) -> np.ndarray:
    """(p, d, d): ``∂L/∂θ_p``."""
    p = theta.size
    dL = np.zeros((p, d, d))
    dL[np.arange(d), np.arange(d), np.arange(d)] = np.exp(theta[:d])
    il, jl = np.tril_indices(d, -1)
    dL[d + np.arange(il.size), il, jl] = 1.0
    return dL


def chol_dK(theta: np.ndarray, d: int) -> np.ndarray:
    """(p, d, d): ``∂K/∂θ_p`` for ``K = L Lᵀ``: ``dL Lᵀ + L dLᵀ``."""
    L = chol_factor(theta, d)
    G = _chol_dL(theta, d) @ L.T
    return 2.0 * symmetric_part(G)


def nearest_positive_definite(K: np.ndarray, *, floor: float = 1e-8) -> np.ndarray:
    """Symmetric ``K`` with eigenvalues clipped at ``floor · max(|λ|)`` (Frobenius projection)."""
    S = symmetric_part(K)
    w, V = np.linalg.eigh(S)
    lo = floor * max(float(np.abs(w).max()), np.finfo(float).tiny)
    P = (V * np.maximum(w, lo)) @ V.T
    return symmetric_part(P)
