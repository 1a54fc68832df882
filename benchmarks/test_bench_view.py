"""The update latency of ``stiffness-pin view`` (issue 24): from a joint slider's change to the
scene's handles moved, for a 7-dof arm with flexible links; target ≤ 50 ms.

Panda (7 dof) with its five arm links as aluminium tubes (virtual joints, [G] Table III) under a
tip wrench: each update runs ``vjm_stiffness``, the loaded equilibrium (``static_equilibrium``,
the deformed ghost) and the handles' updates, on a viser server running on loopback with no
client (what the slider's callback does: :meth:`StiffnessView.set_joint`). The figure is the
median update, recorded as ``seconds view update panda 5 links`` (the issue's absolute target:
an interactive budget, not a ratio to another computation); the table of
benchmarks/conftest.py shows it.
"""

from __future__ import annotations

import numpy as np
import pytest

from stiffness_pin.flexible import Beam, hollow_circular_section

pytest.importorskip("viser")

#: the links with a length (panda_link1 and panda_link5 have zero-length segments)
PANDA_LINKS = ("panda_link2", "panda_link3", "panda_link4", "panda_link6", "panda_link7")
#: the issue's budget from slider to scene (s)
TARGET = 0.050


def test_view_update_panda_flexible_links(benchmark, robots, tools):
    from stiffness_pin.scene.viewer import ViewOptions, serve

    robot = robots["panda"]
    beam = Beam(hollow_circular_section(0.06, 0.05), "aluminium")
    options = ViewOptions(links={lk: beam for lk in PANDA_LINKS})
    k = tools.joint_stiffness_of(robot)
    values = np.linspace(-0.4, 0.4, 9)
    with serve(robot, robot.q0, k, tools.WRENCH, "127.0.0.1", 0, options,
               log=lambda line: None) as view:
        start = view.theta[3]
        step = iter(range(10**9))

        def slider():  # one slider change: the elbow (panda_joint4) to the next value
            view.set_joint(3, start + values[next(step) % len(values)])

        benchmark.pedantic(slider, rounds=15, iterations=1, warmup_rounds=2)
        assert view.updates >= 1 and view.scene.deformed_placements is not None
    stats = getattr(benchmark, "stats", None)
    if not benchmark.disabled and stats is not None:
        median = stats.stats.median
        tools.results["seconds view update panda 5 links"] = median
        benchmark.extra_info["target seconds"] = TARGET
        benchmark.extra_info["met"] = bool(median <= TARGET)
