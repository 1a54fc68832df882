"""Properties the theory predicts: symmetry, exactness, and the SE(3) skew-symmetric structure.

Skew structure [G] (44)–(47). Under CCT on SE(3) the skew part of ``K_C`` is fixed by the
wrench. In this package's ``[f; m]`` / ``[v; ω]`` order ([G] orders ``[m; f]``), with ``[a]``
the cross-product matrix (``pin.skew``)::

    body frame    [G] (44), (45):  skew(K_C) = +½ [[0, [f]], [[f], [m]]]
    spatial frame [G] (47):        skew(K_C) = −½ [[0, [f]], [[f], [m]]]

and no such identity holds in the world_aligned frame (it is not a Lie-group frame of SE(3)).

Exactness [G] (31b), (84) of a stiffness field ``K(x)``: ``∂K_ki/∂x^j = ∂K_kj/∂x^i`` for all
``i, j, k``; on T(3) for a Cartesian field it is [G] (27). A field that is symmetric and exact is
conservative ([G] Sec. II-F, Fig. 3).

This module is the home of the order permutation ``P = [[0, I₃], [I₃, 0]]`` between ``[v; ω]``
and [G]'s ``[ω; v]`` (:func:`reorder`, :data:`ORDER_PERMUTATION`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import InvalidInputError
from .options import SYMMETRY_RTOL
from .quantities import is_symmetric_matrix, skew_part
from .validation import as_float_array, as_vector, check_finite, check_option

#: the block permutation ``P = [[0, I₃], [I₃, 0]]`` between ``[v; ω]`` and [G]'s ``[ω; v]``
#: (its own inverse); read-only
ORDER_PERMUTATION = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])
ORDER_PERMUTATION.flags.writeable = False


def reorder(x) -> np.ndarray:
    """Swap between ``[v; ω]`` (this package, Pinocchio) and ``[ω; v]`` ([G]).

    Parameters
    ----------
    x:
        A 6-vector or a 6×6 matrix.

    Returns
    -------
    numpy.ndarray
        ``P x`` for a vector, ``P K P`` for a matrix, ``P = [[0, I3], [I3, 0]]``; ``P`` is its
        own inverse, so the same call converts both ways.

    Raises
    ------
    InvalidInputError
        Another shape, or a non-finite entry.
    """
    arr = check_finite("x", as_float_array("x", x))
    if arr.shape == (6,):
        return ORDER_PERMUTATION @ arr
    if arr.shape == (6, 6):
        return ORDER_PERMUTATION @ arr @ ORDER_PERMUTATION
    raise InvalidInputError(f"x must be a 6-vector or a (6, 6) matrix; got shape {arr.shape}")


_SKEW_SIGN = {"body": 0.5, "spatial": -0.5}


def skew_identity(wrench, frame: str = "body") -> np.ndarray:
    """The skew part of ``K_C`` that CCT on SE(3) predicts for ``wrench = [f; m]``.

    ``±½ [[0, [f]], [[f], [m]]]``, ``+`` in the body frame [G] (44)/(45), ``−`` in the spatial
    frame [G] (47); ``[a]`` is ``pin.skew(a)``.

    Raises
    ------
    InvalidInputError
        world_aligned (no such identity), an unknown frame or a bad wrench.
    """
    check_option("frame", frame, ("body", "spatial", "world_aligned"))
    if frame == "world_aligned":
        raise InvalidInputError(
            "frame 'world_aligned' has no skew identity: use 'body' ([G] (44)) or 'spatial' "
            "([G] (47))")
    w = as_vector("wrench", wrench, 6)
    f, mom = pin.skew(w[:3]), pin.skew(w[3:])
    return _SKEW_SIGN[frame] * np.block([[np.zeros((3, 3)), f], [f, mom]])


def skew_residual(K, wrench, *, frame: str = "body", relative: bool = True) -> float:
    """``‖skew(K) − skew_identity(wrench, frame)‖_F``, divided by ``‖K‖_F`` when ``relative``."""
    Km = _square("K", K, 6)
    r = float(np.linalg.norm(skew_part(Km) - skew_identity(wrench, frame)))
    if relative:
        scale = float(np.linalg.norm(Km))
        return r / scale if scale > 0 else r
    return r


def wrench_from_skew(K, *, frame: str = "body") -> np.ndarray:
    """Recover ``F = [f; m]`` from the skew part of a CCT stiffness ([G] Fig. 8).

    Inverts :func:`skew_identity`: ``m`` from the angular block, ``f`` from the mean of the two
    off-diagonal blocks (both equal ``±½ [f]``), each read by ``pin.unSkew``.
    """
    check_option("frame", frame, ("body", "spatial"))
    A = skew_part(_square("K", K, 6)) / _SKEW_SIGN[frame]
    Bf = 0.5 * (A[:3, 3:] + A[3:, :3])
    return np.concatenate([pin.unSkew(Bf), pin.unSkew(A[3:, 3:].copy())])


def is_symmetric(K, rtol: float = SYMMETRY_RTOL) -> bool:
    """``‖K − Kᵀ‖_F ≤ rtol ‖K‖_F`` (:func:`stiffness_pin.quantities.is_symmetric_matrix`, the one
    symmetry test; default tolerance :data:`~stiffness_pin.options.SYMMETRY_RTOL`).

    Raises
    ------
    InvalidInputError
        A non-square or non-finite ``K``.
    """
    Km = as_float_array("K", K)
    if Km.ndim != 2 or Km.shape[0] != Km.shape[1]:
        raise InvalidInputError(f"K must be a square matrix; got shape {Km.shape}")
    check_finite("K", Km)
    return is_symmetric_matrix(Km, rtol)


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
    """Check the symmetry and the exactness [G] (31b)/(27) of the stiffness field ``field`` at
    ``x``.

    The field maps coordinates (joint coordinates ξ for a joint stiffness, Cartesian x for a
    T(3)/planar field) to a square matrix of the same size. Exactness is tested by central
    finite differences with step ``h`` (truncation error ``O(h²)``, rounding ``O(ε/h)``):
    the residual ``max |∂K_ki/∂x^j − ∂K_kj/∂x^i|`` is compared with
    ``rtol · (max |∂K| + max |K|)``. Symmetry is the one symmetry test of the package,
    :func:`stiffness_pin.quantities.is_symmetric_matrix` (``‖K − Kᵀ‖_F ≤ SYMMETRY_RTOL ‖K‖_F``:
    ``K`` is evaluated, not differenced); ``symmetry_residual`` reports ``max |K − Kᵀ|``.

    Returns
    -------
    FieldReport

    Raises
    ------
    InvalidInputError
        A non-finite ``x``, or a field that does not return a square matrix of the size of ``x``.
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
    sym_res = 2.0 * float(np.abs(skew_part(K0)).max())  # max |K − Kᵀ|
    # D[k, i, j] − D[k, j, i]: twice the skew part in the last two axes
    exact_res = 2.0 * float(np.abs(skew_part(D)).max())
    tol = rtol * (float(np.abs(D).max()) + scale)
    return FieldReport(
        symmetric=bool(np.all(np.isfinite(K0))) and is_symmetric_matrix(K0),
        exact=bool(exact_res <= tol),
        symmetry_residual=sym_res,
        exactness_residual=exact_res,
        exactness_tolerance=tol,
    )


def is_exact(field: Callable[[np.ndarray], np.ndarray], x, *, h: float = 1e-5,
             rtol: float = 1e-6, integrate: Callable | None = None) -> bool:
    """True when the field satisfies the exactness condition [G] (31b)/(27) at ``x``."""
    return check_field(field, x, h=h, rtol=rtol, integrate=integrate).exact
