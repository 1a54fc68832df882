"""Regenerate the identification example CSVs (fixed seeds): ``python identification_generate.py``.

- ``identification_cartesian.csv``: 40 SO(3) samples around Table IV's R0 from K_C*, loads
  Δm ~ N(0, (2 N·m)²), torque noise 0.02 N·m, rotation noise 0.002 rad (body frame).
- ``identification_se3.csv``: 30 SE(3) samples of a 6×6 K_C = K_pd + skew_identity(F0), F0 below.
- ``identification_two_link.csv``: 16 samples of the two-link arm (K_θ = diag(10, 20) N·m/rad),
  preload 4 N in random directions, increments ~ 0.03 N, exact elastostatic response, noise 0.2 µm.
- ``identification_ur5.csv``: 15 samples of the UR5 (nominal K_θ), se3 body frame, exact
  elastostatics (a wrench that keeps its tip-frame components), preload ~ 300 N / 30 N·m,
  increments ~ 3 N / 0.3 N·m (small enough that the finite-increment curvature, 1.6e-9 rms,
  stays far below the noise), noise 1e-7 (m, rad). Its wrenches are written in the body frame:
  read it with ``read_deflection_csv(..., wrench_frame="body")`` / ``--wrench-frame body``.

Every file but the UR5 one is reproduced to ≤ 6e-17 (round-off of the solves) by this script;
the UR5 file was regenerated when the se3 data moved from the CCT model to the exact response.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from stiffness_pin import load_robot, skew_identity
from stiffness_pin.identification import (
    CARTESIAN_COLUMNS,
    SE3_COLUMNS,
    simulate_deflections,
    simulate_rotational_samples,
    write_deflection_csv,
)
from stiffness_pin.studies.tables import TABLE_IV_K, TABLE_IV_R0

HERE = Path(__file__).parent
#: the SE(3) example's true K_pd (SPD) and initial wrench [f0; m0]
SE3_K_PD = np.diag([2.0e4, 3.0e4, 2.5e4, 300.0, 400.0, 350.0])
SE3_K_PD[0, 4] = SE3_K_PD[4, 0] = 500.0
SE3_K_PD[2, 3] = SE3_K_PD[3, 2] = -300.0
SE3_WRENCH0 = np.array([20.0, -10.0, 40.0, 2.0, -1.5, 3.0])


def _write(path: Path, header, rows) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows([[f"{v:.10g}" for v in r] for r in rows])


def main() -> None:
    rng = np.random.default_rng(20240501)
    dm = 2.0 * rng.standard_normal((40, 3))
    dm_meas, dw_meas, _ = simulate_rotational_samples(
        TABLE_IV_K, TABLE_IV_R0, dm, sigma_torque=0.02, sigma_rotation=0.002, rng=rng)
    _write(HERE / "identification_cartesian.csv", CARTESIAN_COLUMNS, np.hstack([dm_meas, dw_meas]))

    K = SE3_K_PD + skew_identity(SE3_WRENCH0, "body")
    dF = np.hstack([50.0 * rng.standard_normal((30, 3)), 2.0 * rng.standard_normal((30, 3))])
    dX = np.linalg.solve(K, dF.T).T
    dX += np.r_[np.full(3, 1e-6), np.full(3, 1e-5)] * rng.standard_normal(dX.shape)
    _write(HERE / "identification_se3.csv", SE3_COLUMNS, np.hstack([dF, dX]))

    two = load_robot("two-link")
    q = np.array([two.configuration_from_theta(rng.uniform([-1.0, 0.4], [1.0, 2.4]))
                  for _ in range(16)])
    ang = rng.uniform(0.0, 2 * np.pi, 16)
    s = simulate_deflections(two, q, [10.0, 20.0],
                             4.0 * np.column_stack([np.cos(ang), np.sin(ang)]),
                             0.03 * rng.standard_normal((16, 2)), space="planar",
                             noise=2e-7, rng=rng)
    write_deflection_csv(two, HERE / "identification_two_link.csv", s)

    ur5 = load_robot("ur5")
    q = np.array([ur5.random_configuration(rng) for _ in range(15)])
    pre = np.hstack([300.0 * rng.standard_normal((15, 3)), 30.0 * rng.standard_normal((15, 3))])
    inc = np.hstack([3.0 * rng.standard_normal((15, 3)), 0.3 * rng.standard_normal((15, 3))])
    s = simulate_deflections(ur5, q, ur5.nominal_stiffness, pre, inc, space="se3",
                             frame="body", noise=1e-7, rng=rng)
    write_deflection_csv(ur5, HERE / "identification_ur5.csv", s)


if __name__ == "__main__":
    main()
