"""``--scene FILE.glb`` of ``analyze``, ``sag`` and ``map``: the 3-D stiffness scene as a GLB file.

The option is checked before any work (:func:`check_scene_path`); the scene is computed and
encoded in memory (:func:`scene_bytes`: :func:`stiffness_pin.scene.layers.stiffness_scene`, the
robot's meshes, :func:`stiffness_pin.scene.glb.glb_bytes`) before any output file is written, and
written with the commands' one atomic writer (:func:`~stiffness_pin.cli.output.atomic_write`), so
a failure leaves no file. trimesh and yourdfpy are imported only here, when ``--scene`` is given.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import AnalysisError, StiffnessPinError
from ..validation import quoted
from .errors import UsageError
from .output import atomic_write, check_output_path, note


def add_scene_argument(parser: argparse.ArgumentParser, what: str = "") -> None:
    """``--scene FILE.glb``; ``what`` adds the command's own words to the help."""
    parser.add_argument(
        "--scene", metavar="FILE.glb",
        help="also write the 3-D scene as a GLB file (glTF 2.0, any glTF viewer): the robot's "
        "meshes, the tip frame, the force-only compliance ellipsoid (semi-axes scale*sqrt of the "
        "eigenvalues of C_tt), the eigenscrew axes, the wrench and the deformed arm under the "
        "load (magnified, the factor in the file), in the robot's default space" + what)


def check_scene_path(args: argparse.Namespace) -> Path | None:
    """``args.scene`` as a writable ``.glb`` path (usage error otherwise), or ``None``."""
    if args.scene is None:
        return None
    if Path(args.scene).suffix.lower() != ".glb":
        raise UsageError(f"--scene: expected a .glb file name, got {quoted(args.scene)}")
    return check_output_path(args.scene, "--scene")


def check_scene_options(robot, space: str, mapping: str = "cct") -> None:
    """The scene draws the CCT (or virtual-joint) stiffness of the robot's default space:
    another ``--space`` or ``--mapping`` is a usage error."""
    if space != robot.default_space:
        raise UsageError(f"--scene draws the robot's default space {robot.default_space!r}: "
                         f"drop --space {space} (or write the scene in a separate run)")
    if mapping not in ("cct", "all"):
        raise UsageError(f"--scene draws the CCT stiffness ([G] (32), or the virtual-joint one "
                         f"with --links/--passive/--gravity): use --mapping cct, not {mapping}")


def map_cloud_of(wmap):
    """The :class:`~stiffness_pin.scene.layers.MapCloud` of a workspace map held in memory:
    its tip positions coloured by ``k_min`` (NaN where a sample has none)."""
    from ..scene.layers import map_cloud

    return map_cloud(wmap.tip_position, wmap.k_min, quantity="k_min", unit="N/m")


def scene_bytes(robot, q, k_theta, wrench, *, wrench_frame: str, flexible=None,
                max_condition: float, cloud=None) -> bytes:
    """The GLB file's bytes of the scene of ``robot`` at ``q`` (``flexible``: the parsed
    ``--links``/``--passive``/``--gravity``, or ``None``); a note when the meshes fell back to
    the collision geometry or a stick figure. Errors: the library's (one line), anything else
    as an :class:`AnalysisError` naming ``--scene``."""
    from ..scene.glb import glb_bytes
    from ..scene.layers import stiffness_scene
    from ..scene.meshes import robot_meshes

    options = {} if flexible is None else {"links": flexible.links or None,
                                           "passive": flexible.passive,
                                           "gravity": flexible.gravity}
    try:
        scene = stiffness_scene(robot, q, k_theta, wrench, wrench_frame=wrench_frame,
                                max_condition=max_condition, **options)
        meshes = robot_meshes(robot)
        data = glb_bytes(scene, meshes, cloud)
    except StiffnessPinError as exc:
        raise AnalysisError(f"--scene: {exc}") from None
    except (MemoryError, KeyboardInterrupt):
        raise
    except Exception as exc:  # trimesh, yourdfpy or a mesh reader: one line, no file
        raise AnalysisError(f"--scene: cannot draw the scene ({type(exc).__name__}: "
                            f"{' '.join(str(exc).split())})") from None
    if meshes.source != "visual":
        note(f"note: --scene: {meshes.note}")
    return data


def write_scene_file(path: Path, data: bytes) -> Path:
    """Write the GLB bytes atomically (the commands' writer); returns the path."""
    return atomic_write(path, lambda p: p.write_bytes(data))
