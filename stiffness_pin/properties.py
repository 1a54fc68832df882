"""Properties the theory predicts: symmetry, exactness, and the SE(3) skew-symmetric structure.

Skew structure (44)–(47). Under CCT on SE(3) the skew part of ``K_C`` is fixed by the wrench.
In this package's ``[f; m]`` / ``[v; ω]`` order (the paper orders ``[m; f]``), with ``[a]`` the
cross-product matrix::

    body frame    (44), (45):  skew(K_C) = +½ [[0, [f]], [[f], [m]]]
    spatial frame (47):        skew(K_C) = −½ [[0, [f]], [[f], [m]]]

and no such identity holds in the world_aligned frame (it is not a Lie-group frame of SE(3)).

Exactness (31b), (84) of a stiffness field ``K(x)``: ``∂K_ki/∂x^j = ∂K_kj/∂x^i`` for all
``i, j, k``; on T(3) for a Cartesian field it is (27). A field that is symmetric and exact is
conservative (Sec. II-F, Fig. 3).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInputError
from .quantities import skew_part
from .validation import as_float_array, as_vector, check_finite, check_option

#: the block permutation between ``[v; ω]`` and the paper's ``[ω; v]``
ORDER_PERMUTATION = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])


def cross_matrix(a) -> np.ndarray:
    """``[a]``, the 3×3 matrix with ``[a] b = a × b`` (Table I)."""
    x, y, z = as_vector("a", a, 3)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def reorder(x) -> np.ndarray:
    """Swap between ``[v; ω]`` (this package, Pinocchio) and ``[ω; v]`` (the paper).

    For a 6-vector returns ``P x``, for a 6×6 matrix ``P K P`` with ``P = [[0, I3], [I3, 0]]``;
    ``P`` is its own inverse, so the same call converts both ways.
    """
    arr = check_finite("x", as_float_array("x", x))
    if arr.shape == (6,):
        return np.concatenate([arr[3:], arr[:3]])
    if arr.shape == (6, 6):
        return ORDER_PERMUTATION @ arr @ ORDER_PERMUTATION
    raise InvalidInputError(f"x must be a 6-vector or a 6×6 matrix; got shape {arr.shape}")


to_paper_order = reorder
from_paper_order = reorder

_SKEW_SIGN = {"body": 0.5, "spatial": -0.5}


def skew_identity(wrench, frame: str = "body") -> np.ndarray:
    """The skew part of ``K_C`` that CCT on SE(3) predicts for ``wrench = [f; m]``.

    ``±½ [[0, [f]], [[f], [m]]]``, ``+`` in the body frame (44)/(45), ``−`` in the spatial frame
    (47). world_aligned has no such identity and raises ``InvalidInputError``.
    """
    check_option("frame", frame, ("body", "spatial", "world_aligned"))
    if frame == "world_aligned":
        raise InvalidInputError(
            "frame 'world_aligned' has no skew identity: use 'body' (44) or 'spatial' (47)")
    w = as_vector("wrench", wrench, 6)
    f, mom = cross_matrix(w[:3]), cross_matrix(w[3:])
    return _SKEW_SIGN[frame] * np.block([[np.zeros((3, 3)), f], [f, mom]])


def skew_residual(K, wrench, frame: str = "body", *, relative: bool = True) -> float:
    """``‖skew(K) − skew_identity(wrench, frame)‖_F``, divided by ``‖K‖_F`` when ``relative``."""
    Km = _square("K", K, 6)
    r = float(np.linalg.norm(skew_part(Km) - skew_identity(wrench, frame)))
    if relative:
        scale = float(np.linalg.norm(Km))
        return r / scale if scale > 0 else r
    return r


def wrench_from_skew(K, frame: str = "body") -> np.ndarray:
    """Recover ``F = [f; m]`` from the skew part of a CCT stiffness (Fig. 8).

    Inverts :func:`skew_identity`: ``m`` from the angular block, ``f`` from the mean of the two
    off-diagonal blocks (both equal ``±½ [f]``).
    """
    check_option("frame", frame, ("body", "spatial"))
    A = skew_part(_square("K", K, 6)) / _SKEW_SIGN[frame]
    Bf = 0.5 * (A[:3, 3:] + A[3:, :3])
    Bm = A[3:, 3:]
    vee = lambda M: np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]]) / 2
    return np.concatenate([vee(Bf), vee(Bm)])


def is_symmetric(K, rtol: float = 1e-9) -> bool:
    """``‖K − Kᵀ‖_F ≤ rtol ‖K‖_F`` (exactly zero allowed for a zero matrix)."""
    Km = as_float_array("K", K)
    if Km.ndim != 2 or Km.shape[0] != Km.shape[1]:
        raise InvalidInputError(f"K must be a square matrix; got shape {Km.shape}")
    check_finite("K", Km)
    return bool(np.linalg.norm(Km - Km.T) <= rtol * np.linalg.norm(Km))


def _square(name: str, K, size: int) -> np.ndarray:
    Km = as_float_array(name, K)
    if Km.shape != (size, size):
        raise InvalidInputError(f"{name} must be a ({size}, {size}) matrix; got shape {Km.shape}")
    return check_finite(name, Km)


@dataclass(frozen=True)
class FieldReport:
    """Symmetry and exactness of a stiffness field at one point (see :func:`check_field`)."""

    symmetric: bool
    exact: bool
    symmetry_residual: float
    exactness_residual: float
    #: the tolerance the exactness residual was compared with
    exactness_tolerance: float

    @property
    def conservative(self) -> bool:
        return self.symmetric and self.exact


def field_derivative(field: Callable[[np.ndarray], np.ndarray], x, h: float = 1e-5,
                     integrate: Callable | None = None) -> np.ndarray:
    """``D[k, i, j] = ∂K_ki/∂x^j`` by central differences with step ``h``.

    ``integrate(x, dx)`` replaces ``x + dx`` when the coordinates live on a manifold
    (``pin.integrate`` for robots with continuous joints).
    """
    x = np.asarray(x, dtype=float)
    step = (lambda a, d: a + d) if integrate is None else integrate
    K0 = np.asarray(field(x), dtype=float)
    d = K0.shape[1]
    D = np.empty(K0.shape + (d,))
    for j in range(d):
        e = np.zeros(d)
        e[j] = h
        D[:, :, j] = (np.asarray(field(step(x, e))) - np.asarray(field(step(x, -e)))) / (2 * h)
    return D


def check_field(field: Callable[[np.ndarray], np.ndarray], x, *, h: float = 1e-5,
                rtol: float = 1e-6, integrate: Callable | None = None) -> FieldReport:
    """Check the symmetry and the exactness (31b)/(27) of the stiffness field ``field`` at ``x``.

    The field maps coordinates (joint coordinates ξ for a joint stiffness, Cartesian x for a
    T(3)/planar field) to a square matrix of the same size. Exactness is tested by central
    finite differences with step ``h`` (truncation error ``O(h²)``, rounding ``O(ε/h)``):
    the residual ``max |∂K_ki/∂x^j − ∂K_kj/∂x^i|`` is compared with
    ``rtol · (max |∂K| + max |K|)``. Symmetry: ``max |K − Kᵀ| ≤ rtol · max |K|``.
    """
    x = check_finite("x", as_float_array("x", x))
    K0 = np.asarray(field(x), dtype=float)
    if K0.ndim != 2 or K0.shape[0] != K0.shape[1]:
        raise InvalidInputError(f"the field must return a square matrix; got shape {K0.shape}")
    if integrate is None and x.shape != (K0.shape[0],):
        raise InvalidInputError(
            f"the field returns {K0.shape} matrices at a point with shape {x.shape}")
    D = field_derivative(field, x, h=h, integrate=integrate)
    scale = float(np.abs(K0).max())
    sym_res = float(np.abs(K0 - K0.T).max())
    exact_res = float(np.abs(D - D.transpose(0, 2, 1)).max())
    tol = rtol * (float(np.abs(D).max()) + scale)
    return FieldReport(
        symmetric=bool(sym_res <= rtol * scale),
        exact=bool(exact_res <= tol),
        symmetry_residual=sym_res,
        exactness_residual=exact_res,
        exactness_tolerance=tol,
    )


def is_exact(field: Callable[[np.ndarray], np.ndarray], x, *, h: float = 1e-5,
             rtol: float = 1e-6, integrate: Callable | None = None) -> bool:
    """True when the field satisfies the exactness condition (31b)/(27) at ``x``."""
    return check_field(field, x, h=h, rtol=rtol, integrate=integrate).exact
