"""[G] Table IV and Table V of the geometric paper (Sec. VII-C), and the synthetic noise study that
reproduces the Table V procedure with :mod:`stiffness_pin.identification`.

The measured postures and the 40 samples behind Table IV are not published: the study draws
samples around Table IV's posture from its identified stiffness, with torque and tracker noise,
identifies ``K_C`` with the SE(3) structure (87)–(93), and scores held-out predictions with (94)
(docs/guides/identification.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..identification import (
    identify_rotational_stiffness,
    orientation_error,
    predict_orientation,
    simulate_rotational_samples,
)
from ..validation import as_square_matrix

#: test posture R0 of Table IV (moving platform w.r.t. the base)
TABLE_IV_R0 = np.array([[0.9843, -0.0807, 0.1567],
                        [0.0764, 0.9965, 0.0332],
                        [-0.1588, -0.0207, 0.9871]])
#: initial load m0 of Table IV (N·m, body frame)
TABLE_IV_M0 = np.array([0.0705, -2.4331, 1.0767])
#: identified stiffness K_C* of Table IV (N·m/rad)
TABLE_IV_K = np.array([[18.4938, 7.3535, -1.5249],
                       [8.4302, 27.5198, -3.7162],
                       [0.9082, -3.6457, 13.6723]])
#: the load variations of Table V (N·m); the text prints rows 1, 2, 4, 5 (row 3 is missing)
TABLE_V_DM = np.array([[0.5295, -0.4180, -3.5344],
                       [1.8026, 1.1485, -1.4490],
                       [0.7633, -0.0896, -2.9031],
                       [0.7895, 2.4847, 0.1006]])
#: the posture errors E_θ of Table V (rad), rows 1, 2, 4, 5
TABLE_V_ERRORS = np.array([0.0499, 0.0609, 0.0678, 0.0683])
#: the row numbers Table V prints
TABLE_V_ROWS = (1, 2, 4, 5)


@dataclass(frozen=True)
class NoiseStudyRow:
    """One noise level of :func:`rotational_noise_study` (means over the trials)."""

    sigma_torque: float
    sigma_rotation: float
    relative_error: float               # ‖K − K*‖_F / ‖K*‖_F, structured (87)–(93)
    relative_error_unconstrained: float  # the same for plain least squares
    skew_violation_unconstrained: float  # ‖skew(K_ls) − ½[m0]‖_F (N·m/rad)
    min_eigenvalue: float                # smallest eigenvalue of K_pd over all trials
    heldout_error: float                 # mean E_θ (94) on the held-out samples (rad)
    heldout_error_max: float
    trials: int


def rotational_noise_study(noise_levels, *, K=TABLE_IV_K, R0=TABLE_IV_R0, m0=TABLE_IV_M0,
                           n_samples: int = 40, load_scale: float = 2.0, n_trials: int = 50,
                           heldout_dm=None, rng: np.random.Generator | int | None = 0
                           ) -> list[NoiseStudyRow]:
    """The synthetic Sec. VII-C experiment: identify ``K`` from ``n_samples`` noisy samples.

    For every ``(sigma_torque, sigma_rotation)`` in ``noise_levels`` and each trial: draw
    ``Δm_i ~ N(0, load_scale² I)`` (N·m), measure with :func:`simulate_rotational_samples`,
    identify with :func:`identify_rotational_stiffness`, then predict the held-out postures
    (default: the four Table V loads plus a fifth drawn like the others, for the missing row 3)
    and score them with (94) against noisy measured postures.
    """
    rng = np.random.default_rng(rng)
    K = as_square_matrix("K", K, 3)
    Kn = float(np.linalg.norm(K))
    rows = []
    for s_m, s_r in noise_levels:
        err, err_un, skew_un, min_eig, held = [], [], [], [], []
        for _ in range(n_trials):
            dm = load_scale * rng.standard_normal((n_samples, 3))
            dm_meas, dw_meas, _ = simulate_rotational_samples(
                K, R0, dm, sigma_torque=s_m, sigma_rotation=s_r, rng=rng)
            res = identify_rotational_stiffness(dm_meas, dw_meas, m0)
            err.append(np.linalg.norm(res.K - K) / Kn)
            err_un.append(np.linalg.norm(res.K_unconstrained - K) / Kn)
            skew_un.append(res.skew_violation_unconstrained)
            min_eig.append(res.eigenvalues[0])
            test_dm = (np.vstack([TABLE_V_DM, load_scale * rng.standard_normal((1, 3))])
                       if heldout_dm is None else np.atleast_2d(heldout_dm))
            tdm_meas, _, R_meas = simulate_rotational_samples(
                K, R0, test_dm, sigma_torque=s_m, sigma_rotation=s_r, rng=rng)
            R_est = predict_orientation(R0, res.K, tdm_meas)
            held.extend(orientation_error(Rr, Re) for Rr, Re in zip(R_meas, R_est, strict=True))
        rows.append(NoiseStudyRow(
            sigma_torque=float(s_m), sigma_rotation=float(s_r),
            relative_error=float(np.mean(err)), relative_error_unconstrained=float(np.mean(err_un)),
            skew_violation_unconstrained=float(np.mean(skew_un)),
            min_eigenvalue=float(np.min(min_eig)), heldout_error=float(np.mean(held)),
            heldout_error_max=float(np.max(held)), trials=n_trials))
    return rows

