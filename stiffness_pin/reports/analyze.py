"""The ``analyze`` report: the Cartesian stiffness at one configuration and what follows from it.

The library computes, the command line (``stiffness-pin analyze``) parses and formats. For each
requested mapping (CT, CCT [G] (32), ECT [G] (57)/(58), symmetric [G] (51)) the report holds
``K_C``, its symmetric and skew parts, the skew residual against the SE(3) identity
[G] (44)–(47) in the body and spatial frames, the principal translational stiffnesses (force
only, ``(C_tt)⁻¹``, and with the rotations held, ``K_C[:3, :3]``), the eigenscrews and the
centre of stiffness (se3), the tip deflection ``δx = C F`` and the condition number of ``J``.
With flexible links, passive joints or link weights the one result is the virtual-joint
stiffness of [G] Table III (``"vjm"``).

Loads follow the one rule of docs/conventions.md: ``wrench`` is given in ``wrench_frame``
(default ``"world_aligned"``), the results are in ``frame`` (default ``"body"``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import InvalidInputError, SingularConfigurationError
from ..frames import check_wrench_frame, tip_translation, wrench_in_frame
from ..kinematics import task_frame
from ..mappings import cartesian_stiffness, resolve_space
from ..options import (
    FRAME,
    MAPPINGS,
    MAX_CONDITION,
    SPACE_DIM,
    WRENCH_FRAME,
    Frame,
    Singular,
    Space,
)
from ..properties import skew_identity, skew_residual
from ..robot import Robot
from ..screws import center_of_stiffness, eigenscrews
from ..textio import milli
from ..validation import as_stiffness_matrix, as_vector, check_option

__all__ = ["REPORT_ORDER", "UNITS", "analyze", "screw_report", "stiffness_report", "vjm_report"]

#: the order of twists and wrenches in the report
REPORT_ORDER = "linear-angular"

#: the units of the report's quantities
UNITS = {
    "K_se3": "blocks [[N/m, N/rad], [N·m/m, N·m/rad]] in linear-angular order",
    "K_task": "N/m",
    "wrench": "[N, N, N, N·m, N·m, N·m] (se3) or N (translation, planar)",
    "deflection": "[m, m, m, rad, rad, rad] (se3) or m",
    "deflection_mm": "mm", "rotation_mrad": "mrad",
    "joint_stiffness": "N·m/rad (revolute), N/m (prismatic)",
    "theta": "rad (revolute), m (prismatic)", "position": "m",
    "principal_stiffnesses": "N/m (force only, (C_tt)^-1; rotations_held: K_C[:3, :3])",
    "eigenscrews": "stiffness N/rad, pitch m/rad, point m (in frame, from its origin), "
                   "rotational_stiffness N·m/rad, translational_stiffness N/m",
}


def analyze(robot: Robot, q, k_theta, wrench=None, *, wrench_frame: Frame = WRENCH_FRAME,
            frame: Frame = FRAME, space: Space | None = None, mappings: Sequence[str] = ("cct",),
            c=None, S=None, links=None, passive=(), gravity: bool = False,
            max_condition: float = MAX_CONDITION, singular: Singular = "raise") -> dict:
    """The ``analyze`` report for one configuration ``q`` (a dict of arrays, numbers, strings).

    Parameters
    ----------
    robot, q, k_theta, wrench:
        As for :func:`~stiffness_pin.mappings.cartesian_stiffness` (``wrench`` ``None``: no
        load).
    wrench_frame, frame, space, c, S, max_condition, singular:
        As for :func:`~stiffness_pin.mappings.cartesian_stiffness`.
    mappings:
        The mappings to run, of :data:`~stiffness_pin.options.MAPPINGS`; ``"ect"`` without ``c``
        and ``"symmetric"`` without ``S`` are skipped (``report["skipped"]`` says why).
    links, passive, gravity:
        Flexible links, passive joints, link weights: when any is given the one result is the
        virtual-joint stiffness ``"vjm"`` of [G] Table III
        (:func:`stiffness_pin.flexible.vjm_stiffness`) instead of ``mappings``.

    Returns
    -------
    dict
        ``robot``, ``q``, ``theta``, ``joint_stiffness``, ``wrench_given`` (in
        ``wrench_frame``), ``wrench`` (in ``frame``), ``frame``, ``space``, the tip placement,
        ``results`` (one :func:`stiffness_report` per mapping) and ``skipped``.

    Raises
    ------
    InvalidInputError
        A bad input (as the mappings validate them) or an unknown mapping name.
    SingularConfigurationError
        With ``singular="raise"`` at a singular configuration.
    """
    for name in mappings:
        check_option("mappings", name, MAPPINGS)
    space = resolve_space(robot, space)
    tf = task_frame(frame, space)
    check_wrench_frame(wrench_frame, space)
    q = robot.check_configuration(q)
    m = SPACE_DIM[space]
    given = np.zeros(m) if wrench is None else as_vector("wrench", wrench, m)
    M = robot.tip_placement(q)
    F = wrench_in_frame(given, M.rotation, M.translation, wrench_frame, tf, space)
    results, skipped = {}, {}
    if links is not None or tuple(passive) or gravity:
        from ..flexible import vjm_stiffness  # scipy.optimize: only when asked, for start-up

        res = vjm_stiffness(robot, q, k_theta, given, wrench_frame=wrench_frame, frame=tf,
                            space=space, links=links, passive=passive, gravity=gravity,
                            max_condition=max_condition, singular=singular)
        free = res.zero_stiffness_directions.shape[1] > 0
        results["vjm"] = vjm_report(
            res, None if free else stiffness_report(res, M.translation))
        results["vjm"].update(total_sag(robot, q, k_theta, given, wrench_frame=wrench_frame,
                                        frame=tf, space=space, links=links, passive=passive,
                                        gravity=gravity, max_condition=max_condition))
        mappings = ()
    Kt = None
    for name in mappings:
        if name == "ect" and c is None:
            skipped[name] = "needs c (the ECT vector c of [G] (57))"
            continue
        if name == "symmetric" and S is None:
            skipped[name] = "needs S (the symmetric matrix S of [G] (51))"
            continue
        res = cartesian_stiffness(robot, q, k_theta, given, wrench_frame=wrench_frame, frame=tf,
                                  space=space, mapping=name, c=c if name == "ect" else None,
                                  S=S if name == "symmetric" else None,
                                  max_condition=max_condition, singular=singular)
        Kt = res.k_theta
        results[name] = stiffness_report(res, M.translation)
    if Kt is None:
        Kt = as_stiffness_matrix("k_theta", k_theta, robot.nv)
    return {
        "command": "analyze", "robot": robot.name, "source": robot.source, "tip": robot.tip,
        "nq": robot.nq, "nv": robot.nv, "joint_names": robot.joint_names,
        "locked": robot.locked, "q": q, "theta": robot.theta_from_configuration(q),
        "joint_stiffness": Kt, "wrench_given": given, "wrench_frame": wrench_frame,
        "wrench": F, "frame": tf, "space": space, "order": REPORT_ORDER,
        "max_condition": float(max_condition), "tip_position": M.translation.copy(),
        "tip_rotation": M.rotation.copy(), "mappings": list(results), "results": results,
        "skipped": skipped, "units": UNITS,
    }


def stiffness_report(res, tip_position: np.ndarray) -> dict:
    """The report of one result (a :class:`~stiffness_pin.mappings.StiffnessResult` or a
    :class:`~stiffness_pin.flexible.VJMResult`) under its wrench ``res.wrench`` (in
    ``res.frame``), with the tip at ``tip_position`` (world, m).

    Returns
    -------
    dict
        ``K``, its parts, the skew residual against [G] (44)–(47) (body, spatial), the
        compliance, ``k_g``, the principal stiffnesses and directions, the eigenscrews and the
        centre of stiffness (se3), the deflection (SI, and in mm/mrad through
        :func:`stiffness_pin.textio.milli`), the condition number of ``J`` and ``singular``.
    """
    frame, space = res.frame, res.space
    C = res.compliance
    F = res.wrench  # in the result's frame
    defl = C @ F  # δx = C F, in the result's frame (mappings.deflection)
    dp = tip_translation(defl, tip_position, frame, space)  # the tip point, also for spatial
    out = {
        "mapping": res.mapping, "finite": res.finite, "note": res.note,
        "K": res.K, "symmetric": None, "skew": None, "skew_identity": None,
        "skew_residual": None, "skew_residual_abs": None, "compliance": C, "k_g": res.k_g,
        "principal_stiffnesses": None, "principal_directions": None,
        "principal_stiffnesses_rotations_held": None, "principal_directions_rotations_held": None,
        "eigenscrews": None, "center_of_stiffness": None, "screw_note": "",
        "deflection": defl, "deflection_mm": milli(dp),
        "deflection_norm_mm": milli(np.linalg.norm(dp)),
        "rotation_mrad": milli(defl[3:]) if space == "se3" else None,
        "rotation_norm_mrad": milli(np.linalg.norm(defl[3:])) if space == "se3" else None,
        "condition_number": res.condition_number, "singular": bool(res.singular),
        "c": res.c, "S": res.S,
    }
    try:  # force only, (C_tt)⁻¹: needs the compliance only (also for n < m, where C_tt is full)
        out.update(principal_stiffnesses=res.principal_stiffnesses,
                   principal_directions=res.principal_directions)
    except SingularConfigurationError:
        pass
    if res.finite:
        out.update(symmetric=res.symmetric, skew=res.skew,
                   principal_stiffnesses_rotations_held=res.principal_stiffnesses_rotations_held,
                   principal_directions_rotations_held=res.principal_directions_rotations_held)
        if space == "se3":
            out.update(screw_report(res.K))
        if space == "se3" and frame in ("body", "spatial"):
            out.update(skew_identity=skew_identity(F, frame),
                       skew_residual=skew_residual(res.K, F, frame=frame),
                       skew_residual_abs=skew_residual(res.K, F, frame=frame, relative=False))
    return out


def screw_report(K: np.ndarray) -> dict:
    """The ``eigenscrews`` and ``center_of_stiffness`` blocks of a 6×6 ``K`` (of its symmetric
    part), or ``None`` with the reason in ``screw_note``."""
    try:
        e, c = eigenscrews(K), center_of_stiffness(K)
    except InvalidInputError as exc:
        return {"screw_note": str(exc)}
    return {"screw_note": e.note,
            "eigenscrews": {"stiffness": e.stiffness, "pitch": e.pitch, "direction": e.direction,
                            "point": e.point, "rotational_stiffness": e.rotational_stiffness,
                            "translational_stiffness": e.translational_stiffness},
            "center_of_stiffness": {
                "point": c.point, "translational_stiffnesses": c.translational_stiffnesses,
                "translational_axes": c.translational_axes,
                "rotational_stiffnesses": c.rotational_stiffnesses,
                "rotational_axes": c.rotational_axes, "coupling": c.coupling,
                "coupling_axes": c.coupling_axes}}


#: what ``deflection`` is with the link weights, and what ``sag`` is (the labels of the report)
DEFLECTION_WITH_WEIGHTS = ("incremental: C F under the wrench alone, linear at q (the weights "
                           "enter through their stiffness; their own sag is in the total sag)")
DEFLECTION_WITHOUT_WEIGHTS = ("the deflection C F under the wrench, linear at q (the displacement "
                              "from the unloaded pose)")
SAG_WHAT = ("total: the tip's displacement from the weightless, unloaded pose under the link "
            "weights and the wrench (the static equilibrium, world axes)")


def total_sag(robot: Robot, q, k_theta, wrench=None, *, wrench_frame: Frame = WRENCH_FRAME,
              frame: Frame = FRAME, space: Space | None = None, links=None, passive=(),
              gravity: bool = False, max_condition: float = MAX_CONDITION) -> dict:
    """The ``deflection_what``, ``sag`` and ``sag_note`` keys of a virtual-joint report.

    The deflection of a stiffness report is incremental (``C F`` under the wrench at ``q``, the
    weights entering only through their stiffness ``∂g/∂q``); with ``gravity`` the total
    displacement of the tip from the weightless, unloaded pose ``q`` is the static equilibrium
    under the weights and the wrench (:func:`stiffness_pin.equilibrium.static_equilibrium`,
    the same options): ``sag`` holds its ``tip_translation`` (mm) and ``tip_rotation`` (mrad,
    rotation vector), world axes, and Newton's ``iterations``. ``None`` without ``gravity`` or
    when no stable equilibrium is found (``sag_note`` says why). ``deflection_what`` labels the
    report's deflection.
    """
    from ..equilibrium import static_equilibrium  # scipy: only with the weights
    from ..errors import ConvergenceError, UnstableEquilibriumError

    if not gravity:
        return {"deflection_what": DEFLECTION_WITHOUT_WEIGHTS, "sag": None,
                "sag_note": "no link weights (--gravity)"}
    try:
        eq = static_equilibrium(robot, q, k_theta, wrench, wrench_frame=wrench_frame,
                                frame=frame, space=space, links=links, passive=passive,
                                gravity=True, max_condition=max_condition)
    except (ConvergenceError, UnstableEquilibriumError, SingularConfigurationError) as exc:
        return {"deflection_what": DEFLECTION_WITH_WEIGHTS, "sag": None,
                "sag_note": f"no total sag: {exc}"}
    sag = {"what": SAG_WHAT, "tip_translation_mm": milli(eq.tip_translation),
           "tip_translation_norm_mm": milli(float(np.linalg.norm(eq.tip_translation))),
           "tip_rotation_mrad": milli(eq.tip_rotation),
           "tip_rotation_norm_mrad": milli(float(np.linalg.norm(eq.tip_rotation))),
           "iterations": int(eq.iterations)}
    return {"deflection_what": DEFLECTION_WITH_WEIGHTS, "sag": sag, "sag_note": ""}


def vjm_report(res, base: dict | None) -> dict:
    """The report of a virtual-joint stiffness ([G] Table III): ``base`` (the
    :func:`stiffness_report`, when the compliance is finite) plus ``equation``, ``links``,
    ``passive``, ``gravity``, ``zero_stiffness_directions`` (columns), ``coordinates`` (the
    augmented coordinates), ``k_g`` (the geometric stiffness [G] (32) on them) and ``k_gravity``
    (``∂g/∂ξ``, ``None`` without the weights)."""
    out = dict(base) if base is not None else {
        "mapping": "vjm", "finite": True, "note": res.note, "K": res.K,
        "symmetric": res.symmetric, "skew": res.skew, "compliance": None,
        "deflection": None, "deflection_mm": None, "deflection_norm_mm": None,
        "rotation_mrad": None, "rotation_norm_mrad": None,
        "condition_number": res.condition_number, "singular": bool(res.singular),
        "principal_stiffnesses": None, "principal_directions": None}
    out.update(equation=res.equation, links=list(res.links), passive=list(res.passive),
               gravity=res.gravity, zero_stiffness_directions=res.zero_stiffness_directions,
               coordinates=list(res.coordinates), k_g=res.k_g, k_gravity=res.k_gravity)
    return out
