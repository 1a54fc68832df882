"""[G] Table III row 4, (128): a parallel robot whose passive joints are elastic.

The platform is any object with the parallel-robot kinematics of
:class:`stiffness_pin.studies.stewart.StewartGough`: ``base`` (6, 3) world anchors, ``anchors``
(6, 3) platform anchors in the platform frame, ``home`` (3,) the platform origin at the home pose
(``R = I``), ``leg_vectors(R, p)``, ``jacobian(R, p, max_condition=)`` and
``jacobian_derivative(R, p, J=)`` (body twists ``[v; ω]``, leg rates ``ξ̇``).

Passive coordinates λ (4 per leg, 24): the leg direction ``u_i = ℓ_i/|ℓ_i|`` seen by the base
joint, ``E_iᵀ u_i``, and by the platform joint, ``E_iᵀ Rᵀ u_i``: the bending angles of the two
joints to first order (the platform joint's rotation about the leg axis is free: not modelled).

``E_i = [e_1, e_2]`` (3×2) is a constant matrix per leg, fixed at the home pose (``R = I``,
origin ``home``), where ``u_i⁰`` is the home direction of leg ``i`` (world axes, which are also
the platform's there): ``e_1 = u_i⁰ × h / |u_i⁰ × h|`` with the helper ``h = z`` (``x`` when
``|u_i⁰ · z| ≥ 0.9``, a leg within 25.8° of vertical) and ``e_2 = u_i⁰ × e_1``, so that
``(e_1, e_2, u_i⁰)`` is a right-handed orthonormal frame and the two columns are unit vectors
normal to the leg at home. ``E_iᵀ u_i`` are the components of the current leg direction across
the home leg (zero at home; ``sin`` of the tilt to first order); the base joint reads ``u_i``
in world axes, the platform joint ``Rᵀ u_i`` in platform axes, against the same ``E_i``.
(``E_i`` here is not [G]'s ``E_i`` of (123)–(124), the coordinate vector field
``∂/∂ξ^i``; [G] gives (128) for any ``λ(ξ)`` and no passive coordinates of the platform, whose
legs are springs only in [G] Sec. VI-B: these λ are this module's choice.)
Derivatives are along body twists ``δ = [δv; δω]`` of the platform (``g exp(εδ)``), as for
``∂J/∂ξ``. With ``G = ∂λ/∂ξ`` ([G] (121)) and ``τ_λ = K_λ (λ − λ_ref)``::

    K_I = (∂Gᵀ/∂ξ) τ_λ + Gᵀ K_λ G,     K_C = J⁻ᵀ (K_θ + K_I − K_g) J⁻¹        [G] (128)

``K_I`` is the Hessian of ``½ (λ − λ_ref)ᵀ K_λ (λ − λ_ref)`` in the leg lengths.
"""

from __future__ import annotations

import numpy as np

from ..congruence import congruence_stiffness, geometric_stiffness_from, joint_matrix
from ..options import MAX_CONDITION


def _normal_bases(platform) -> np.ndarray:
    """E (6, 3, 2): per leg ``[e_1, e_2]``, unit vectors normal to the leg's home direction
    ``u`` (``R = I``, origin ``platform.home``): ``e_1 = u × h/|u × h|`` (``h = z``, or ``x``
    when ``|u_z| ≥ 0.9``), ``e_2 = u × e_1``; ``(e_1, e_2, u)`` right-handed (module
    docstring)."""
    u = platform.leg_vectors(np.eye(3)[None], np.asarray(platform.home)[None])[0]
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    helper = np.where(np.abs(u[:, 2:3]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
    e1 = np.cross(u, helper)
    e1 /= np.linalg.norm(e1, axis=-1, keepdims=True)
    return np.stack([e1, np.cross(u, e1)], axis=-1)


def passive_joint_coordinates(platform, R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """λ (P, 24) at the poses ``(R, p)``: per leg ``[E_iᵀ u_i, E_iᵀ Rᵀ u_i]`` (see above)."""
    E = _normal_bases(platform)
    ell = platform.leg_vectors(R, p)
    u = ell / np.linalg.norm(ell, axis=-1, keepdims=True)
    ut = np.einsum("pji,plj->pli", R, u)
    lam = np.concatenate([np.einsum("lij,pli->plj", E, u), np.einsum("lij,pli->plj", E, ut)],
                         axis=-1)
    return lam.reshape(R.shape[0], 24)


def _direction_derivatives(platform, R, p, T, second: bool):
    """First (6 legs, K, 3) and, if asked, mixed second (6, K, K, 3) derivatives of ``u`` and
    ``ũ = Rᵀu`` along the body twists ``T`` (6, K) at one pose."""
    a = platform.anchors
    ell = p + a @ R.T - platform.base
    L = np.linalg.norm(ell, axis=-1)
    u = ell / L[:, None]
    v, w = T[:3].T[None], T[3:].T[None]                                 # (1, K, 3)
    inner = v + np.cross(w, a[:, None, :])                              # v_k + ω_k × a (6, K, 3)
    Dl = inner @ R.T                                                    # R (…)
    P = np.eye(3) - u[:, :, None] * u[:, None, :]
    Du = np.einsum("lij,lkj->lki", P, Dl) / L[:, None, None]
    RtDu = Du @ R
    ut = u @ R
    Dut = -np.cross(w, ut[:, None, :]) + RtDu
    if not second:
        return Du, Dut, None, None
    D2l = np.cross(w[:, :, None, :], inner[:, None, :, :]) @ R.T       # R ω_j × (v_k + ω_k × a)
    ua = np.einsum("li,lki->lk", u, Dl)
    ab = np.einsum("lji,lki->ljk", Dl, Dl)
    uu = u[:, None, None, :]
    f2 = (-Dl[:, :, None, :] * ua[:, None, :, None] - Dl[:, None, :, :] * ua[:, :, None, None]
          - uu * ab[..., None] + 3 * uu * (ua[:, :, None] * ua[:, None, :])[..., None])
    D2u = f2 / (L**2)[:, None, None, None] + np.einsum("lij,lmkj->lmki", P, D2l) / \
        L[:, None, None, None]
    D2ut = (-np.cross(w[:, None, :, :], Dut[:, :, None, :])
            - np.cross(w[:, :, None, :], RtDu[:, None, :, :]) + D2u @ R)
    return Du, Dut, D2u, D2ut


def _project(E: np.ndarray, Du: np.ndarray, Dut: np.ndarray) -> np.ndarray:
    """Per leg ``[E_iᵀ Du, E_iᵀ Dũ]`` → (24, …) for derivative arrays (6, …, 3)."""
    b = np.einsum("lij,l...i->l...j", E, Du)
    t = np.einsum("lij,l...i->l...j", E, Dut)
    out = np.concatenate([b, t], axis=-1)                               # (6, …, 4)
    return np.moveaxis(out, -1, 1).reshape((24,) + out.shape[1:-1])


def passive_joint_stiffness(platform, R, p, K_lambda, lambda_ref):
    """``K_I = (∂Gᵀ/∂ξ) τ_λ + Gᵀ K_λ G`` of [G] (128) at the pose ``(R, p)`` (one pose, (3, 3) and
    (3,)), with ``G = ∂λ/∂ξ`` [G] (121) (24, 6), ``τ_λ = K_λ (λ − λ_ref)`` the passive joint torques
    and ``K_λ`` (24, 24) their stiffness. Returns ``(K_I, G, τ_λ)``.

    ``∂²λ_p/∂ξ_j∂ξ_k = D²λ_p[J e_j, J e_k] + Dλ_p[∂(J e_k)/∂ξ^j]``: second derivatives along the
    body twists of the columns of ``J`` plus the first along ``∂J/∂ξ`` (:meth:`StewartGough.
    jacobian_derivative`); the Hessian of ``½ (λ − λ_ref)ᵀ K_λ (λ − λ_ref)`` in the leg lengths.
    """
    R, p = np.asarray(R, dtype=float), np.asarray(p, dtype=float)
    K_lambda = np.asarray(K_lambda, dtype=float)
    E = _normal_bases(platform)
    J = platform.jacobian(R[None], p[None])[0]
    dJ = platform.jacobian_derivative(R[None], p[None], J=J[None])[0]  # [:, k, j] = ∂J e_k/∂ξ^j
    Du, Dut, D2u, D2ut = _direction_derivatives(platform, R, p, J, second=True)
    G = _project(E, Du, Dut)                                             # (24, 6)
    d1, d1t, _, _ = _direction_derivatives(platform, R, p, dJ.reshape(6, 36), second=False)
    along_dJ = _project(E, d1, d1t).reshape(24, 6, 6).transpose(0, 2, 1)   # [p, j, k]
    hess = _project(E, D2u, D2ut) + along_dJ                             # (24, 6, 6)
    lam = passive_joint_coordinates(platform, R[None], p[None])[0]
    tau = K_lambda @ (lam - np.asarray(lambda_ref, dtype=float))
    K_I = np.einsum("p,pjk->jk", tau, hess) + G.T @ K_lambda @ G
    return K_I, G, tau


def elastic_passive_stiffness(platform, R, p, k_theta, wrench, K_lambda, lambda_ref, *,
                              max_condition: float = MAX_CONDITION) -> np.ndarray:
    """[G] (128): ``K_C = J⁻ᵀ (K_θ + K_I − K_g) J⁻¹`` of the platform with elastic legs ``K_θ``
    and elastic passive joints (:func:`passive_joint_stiffness`), under the body wrench ``F``
    (the platform's frame: the Jacobian of a parallel robot is given in it)."""
    R, p = np.asarray(R, dtype=float), np.asarray(p, dtype=float)
    K_I, _, _ = passive_joint_stiffness(platform, R, p, K_lambda, lambda_ref)
    J = platform.jacobian(R[None], p[None], max_condition=max_condition)
    dJ = platform.jacobian_derivative(R[None], p[None], J=J)
    K_g = geometric_stiffness_from(dJ, np.asarray(wrench, dtype=float)[None])
    A = joint_matrix("cct", np.asarray(k_theta, dtype=float) + K_I, K_g)
    return congruence_stiffness(J, A, max_condition=max_condition, row_offset=None).K[0]
