"""Helpers shared by the test modules (imported as ``support``; conftest names clash with
``benchmarks/conftest.py`` when both folders are collected in one run).

Equations are cited as in docs/conventions.md: [G] "A Geometric Framework for Stiffness Mappings
of Compliant Robotic Systems on the Special Euclidean Group", [P] "Primer Regulated and Oriented
Modeling and Parameter Tuning for Stiffness Modeling in Robotics".
"""

from __future__ import annotations

import functools
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

import stiffness_pin as sp


@functools.cache
def robot(name: str) -> sp.Robot:
    """A catalog robot, loaded once per session (loading parses URDF text)."""
    return sp.load_robot(name)


def well_conditioned_configuration(r: sp.Robot, rng: np.random.Generator, space: str = "se3",
                                   limit: float = 200.0) -> np.ndarray:
    """A random configuration inside the limits whose task Jacobian is well conditioned."""
    frame = "body" if space == "se3" else "world_aligned"
    for _ in range(200):
        q = r.random_configuration(rng)
        if np.linalg.cond(sp.task_jacobian(r, q, frame=frame, space=space)) < limit:
            return q
    raise RuntimeError(f"no well-conditioned configuration found for {r.name}")


# -- independent oracles ----------------------------------------------------------------------
# Nothing below calls the package's mappings: references built from Pinocchio directly, finite
# differences and closed forms, so that a test compares the code with something it did not compute.

_PIN_FRAMES = {"body": pin.LOCAL, "spatial": pin.WORLD, "world_aligned": pin.LOCAL_WORLD_ALIGNED}

#: link lengths of the two-link arm of [G] Sec. VI-A (m)
L1, L2 = 0.29, 0.23


def rel(a: np.ndarray, b: np.ndarray) -> float:
    """``max|a − b| / max|b|``."""
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


def pin_jacobian(r: sp.Robot, q: np.ndarray, frame: str = "body") -> np.ndarray:
    """The tip Jacobian (6, nv) from ``pin.computeFrameJacobian`` on fresh data."""
    data = r.model.createData()
    return pin.computeFrameJacobian(r.model, data, q, r.tip_id, _PIN_FRAMES[frame]).copy()


def pin_jacobian_derivative(r: sp.Robot, q: np.ndarray, frame: str = "body") -> np.ndarray:
    """``dJ[:, j, k] = ∂J[:, j]/∂ξ^k`` from Pinocchio's Jacobian time variation with ``v = e_k``
    (an algorithm other than the kinematic Hessian the package uses; exact to rounding)."""
    model, data = r.model, r.model.createData()
    dJ = np.empty((6, r.nv, r.nv))
    for k in range(r.nv):
        v = np.zeros(r.nv)
        v[k] = 1.0
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        pin.updateFramePlacements(model, data)
        dJ[:, :, k] = pin.getFrameJacobianTimeVariation(model, data, r.tip_id, _PIN_FRAMES[frame])
    return dJ


def pin_geometric_stiffness(r: sp.Robot, q: np.ndarray, F: np.ndarray, frame: str = "body",
                            rows: slice = slice(0, 6)) -> np.ndarray:
    """``K_g[:, k] = (∂J/∂ξ^k)ᵀ F`` [G] (32) from :func:`pin_jacobian_derivative`."""
    dJ = pin_jacobian_derivative(r, q, frame)[rows]
    return np.column_stack([dJ[:, :, k].T @ F for k in range(r.nv)])


def fd_geometric_stiffness(r: sp.Robot, q: np.ndarray, F: np.ndarray, frame: str = "body",
                           h: float = 1e-6, rows: slice = slice(0, 6)) -> np.ndarray:
    """``K_g = ∂(Jᵀ F)/∂ξ`` at fixed ``F`` [G] (32) by central differences of Pinocchio's Jacobian
    along ``pin.integrate`` (truncation ~h²|∂³J||F|, rounding ~ε|J||F|/h)."""
    cols = []
    for k in range(r.nv):
        e = np.zeros(r.nv)
        e[k] = h
        tp = pin_jacobian(r, pin.integrate(r.model, q, e), frame)[rows].T @ F
        tm = pin_jacobian(r, pin.integrate(r.model, q, -e), frame)[rows].T @ F
        cols.append((tp - tm) / (2 * h))
    return np.column_stack(cols)


def ect_reference(r: sp.Robot, q: np.ndarray, k_theta, F: np.ndarray, c: np.ndarray,
                  frame: str = "body") -> np.ndarray:
    """ECT from Pinocchio's J and ∂J with explicit inverses: the joint-space form [G] (57)
    ``J⁻ᵀ (K_θ − K_g − Jᵀ c τᵀ) J⁻¹``, ``τ = Jᵀ F``, for square J (the package computes the
    virtual-work form [G] (58)); for n > m, where [G] (58) is the definition,
    ``C⁻¹ − c Fᵀ`` with the compliance form ``C = J (K_θ − K_g)⁻¹ Jᵀ`` of [G] Table II."""
    Kt = np.diag(k_theta) if np.ndim(k_theta) == 1 else np.asarray(k_theta, dtype=float)
    J = pin_jacobian(r, q, frame)
    Kg = pin_geometric_stiffness(r, q, F, frame)
    if r.nv == 6:
        Ji = np.linalg.inv(J)
        return Ji.T @ (Kt - Kg - J.T @ np.outer(c, J.T @ F)) @ Ji
    return np.linalg.inv(J @ np.linalg.inv(Kt - Kg) @ J.T) - np.outer(c, F)


def _deflection(r, q_rest, Kt, F, frame, rows, start):
    """The joint deflection Δ of the static equilibrium ``K_θ Δ = J(q_rest ⊕ Δ)ᵀ F`` (F fixed in
    the frame of J), by fixed-point iteration: a contraction with factor ~‖K_θ⁻¹ K_g‖ ≪ 1 here,
    run until the update is at the rounding level of Δ."""
    d = start
    for _ in range(200):
        J = pin_jacobian(r, pin.integrate(r.model, q_rest, d), frame)[rows]
        new = np.linalg.solve(Kt, J.T @ F)
        done = np.abs(new - d).max() <= 4 * np.finfo(float).eps * np.abs(new).max()
        d = new
        if done:
            return d
    raise RuntimeError("the equilibrium iteration did not converge")


def equilibrium_compliance(r: sp.Robot, q: np.ndarray, k_theta, F: np.ndarray,
                           frame: str = "body", rows: slice = slice(0, 6)) -> np.ndarray:
    """The tangent compliance ``dx/dF`` of the loaded elastostatic equilibrium, by central
    differences: the physics that CCT [G] (32) linearises, computed without the mapping.

    ``q`` is made the equilibrium under ``F``: the rest configuration is
    ``q_rest = q ⊖ K_θ⁻¹ J(q)ᵀ F``. Each wrench component is moved by ``±eps``, the equilibrium
    re-solved, and the tip motion is ``dx = J(q) dξ``. Relative errors: truncation
    ~(eps/k)² (k the smallest joint stiffness: the joint step is ~eps/k rad on metre-sized
    links), rounding ~ε |F| / eps; ``eps = (ε |F| k²)^⅓`` balances them, leaving
    ~(ε |F| / k)^⅔: 1e-13 for 30 N on 1e4 N·m/rad, 1e-11 for 300 N on 3e3 N·m/rad.
    """
    Kt = np.diag(k_theta) if np.ndim(k_theta) == 1 else np.asarray(k_theta, dtype=float)
    F = np.asarray(F, dtype=float)
    J = pin_jacobian(r, q, frame)[rows]
    d0 = np.linalg.solve(Kt, J.T @ F)
    q_rest = pin.integrate(r.model, q, -d0)
    k = np.linalg.svd(Kt, compute_uv=False)[-1]
    eps = (np.finfo(float).eps * max(1.0, np.abs(F).max()) * k * k) ** (1 / 3)
    cols = []
    for i in range(F.size):
        e = np.zeros(F.size)
        e[i] = eps
        dp = _deflection(r, q_rest, Kt, F + e, frame, rows, d0)
        dm = _deflection(r, q_rest, Kt, F - e, frame, rows, d0)
        cols.append(J @ (dp - dm) / (2 * eps))
    return np.column_stack(cols)


def two_link_closed_form(xi, k_theta, f=(0.0, 0.0), c=None):
    """The planar two-link arm of [G] Sec. VI-A in closed form: ``(J, K_g, C, K_C)`` of CCT.

    ``p = [l1 c1 + l2 c12, l1 s1 + l2 s12]``, ``J = ∂p/∂ξ``; for the world-axes force
    ``f``, ``K_g = −[[p·f, b], [b, b]]`` with ``b = l2 (c12 f_x + s12 f_y)`` [G] (32);
    ``A = K_θ − K_g`` (``k_theta`` the diagonal or the 2×2 matrix), ``C = J adj(A) Jᵀ / det A``
    and ``K_C = adj(J)ᵀ A adj(J) / det(J)²`` with ``det J = l1 l2 sin ξ²``. With ``c``,
    ``K_C`` is ECT in the joint-space form [G] (57): ``A − Jᵀ c τᵀ`` with ``τ = Jᵀ f`` replaces
    ``A`` (``C`` stays that of CCT).
    """
    x1, x2 = xi
    Kt = np.diag(k_theta) if np.ndim(k_theta) == 1 else np.asarray(k_theta, dtype=float)
    fx, fy = f
    s1, c1, s12, c12 = np.sin(x1), np.cos(x1), np.sin(x1 + x2), np.cos(x1 + x2)
    px, py = L1 * c1 + L2 * c12, L1 * s1 + L2 * s12
    J = np.array([[-py, -L2 * s12], [px, L2 * c12]])
    b = L2 * (c12 * fx + s12 * fy)
    Kg = -np.array([[px * fx + py * fy, b], [b, b]])
    A = Kt - Kg
    adjA = np.array([[A[1, 1], -A[0, 1]], [-A[1, 0], A[0, 0]]])
    C = J @ adjA @ J.T / (A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0])
    adjJ = np.array([[J[1, 1], -J[0, 1]], [-J[1, 0], J[0, 0]]])
    if c is not None:
        A = A - J.T @ np.outer(c, J.T @ np.asarray(f, dtype=float))
    K = adjJ.T @ A @ adjJ / (L1 * L2 * np.sin(x2)) ** 2
    return J, Kg, C, K


#: the checkout (tests may import the installed package, whose folder is elsewhere)
ROOT = Path(__file__).resolve().parent.parent


def load_file_module(path: Path, name: str):
    """The Python file ``path`` (a docs script, a conftest) imported as module ``name``: the
    scripts of ``docs/scripts/`` are not a package. Registered in ``sys.modules`` (dataclasses
    resolve their module by name)."""
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def serial_urdf(name: str, links, tip: str, tip_offset: float) -> str:
    """A serial chain along x from a massless ``base``: ``links`` are ``(link, mass, com_x,
    joint, origin_x, axis)`` (the revolute ``joint`` moves ``link``, placed ``origin_x`` along x
    from the previous link's joint about ``axis``, e.g. ``"0 1 0"``; the centre of mass
    ``com_x`` along x, an inertia of 1e-3 kg·m² per axis), then a massless ``tip`` on a fixed
    joint ``tip_offset`` along x from the last link's joint."""
    parts, parent = [f'<robot name="{name}"><link name="base"/>'], "base"
    inertia = '<inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/>'
    for link, mass, com_x, joint, origin_x, axis in links:
        parts.append(f'<link name="{link}"><inertial><mass value="{mass}"/>'
                     f'<origin xyz="{com_x} 0 0"/>{inertia}</inertial></link>'
                     f'<joint name="{joint}" type="revolute"><parent link="{parent}"/>'
                     f'<child link="{link}"/><origin xyz="{origin_x} 0 0"/>'
                     f'<axis xyz="{axis}"/><limit lower="-3" upper="3" effort="1" '
                     'velocity="1"/></joint>')
        parent = link
    parts.append(f'<link name="{tip}"/><joint name="{tip}_joint" type="fixed"><parent '
                 f'link="{parent}"/><child link="{tip}"/><origin xyz="{tip_offset} 0 0"/>'
                 '</joint></robot>')
    return "".join(parts)
