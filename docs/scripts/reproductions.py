"""Generate the numbers of docs/reproductions.md from the package's public API.

The page is hand-written prose with generated blocks between marker comments::

    <!-- generated: NAME -->
    ...
    <!-- /generated: NAME -->

This script recomputes every block (the studies of the two papers with ``stiffness_pin.studies``,
``stiffness_pin.identification`` and ``stiffness_pin.studies.prompt``) and writes them into the
page; ``tests/test_reproductions.py`` runs the same generation and fails when the committed page
differs, so a change in the numbers shows.

Usage (from the repository root)::

    python docs/scripts/reproductions.py            # rewrite the blocks of docs/reproductions.md
    python docs/scripts/reproductions.py --check    # exit 1 when the page is not up to date
    python docs/scripts/reproductions.py --figures  # also redraw docs/fig5.png, fig7_*, fig8

Numbers that are round-off (below :data:`ROUND_OFF` in absolute value) are printed as such, so
the page does not depend on the last bits of one machine's arithmetic.
"""

from __future__ import annotations

import argparse
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from stiffness_pin import studies
from stiffness_pin.identification import (
    identify_rotational_stiffness,
    orientation_error,
    predict_orientation,
    project_rotation,
    read_cartesian_csv,
)
from stiffness_pin.studies import prompt as prompt_study
from stiffness_pin.studies import tables

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "reproductions.md"
#: the steps around each closed path: the paper's 7200 (and half of it for the ratios)
STEPS = studies.PAPER_STEPS
#: trials per noise level of the identification study (the seed is 0)
NOISE_TRIALS = 50
NOISE_LEVELS = ((0.0, 0.0), (0.005, 0.0005), (0.02, 0.002), (0.05, 0.005), (0.1, 0.01),
                (0.2, 0.02), (0.3, 0.03))
#: |x| below this is round-off: printed as "< 1e-9"
ROUND_OFF = 1e-9
#: a closure ratio (at 2× steps) below this is a point function (first-order error halves)
POINT_RATIO = 0.75
#: the Cartesian identification file (40 samples drawn from Table IV's K_C*): 35 fit, 5 held out
CARTESIAN_CSV = ROOT / "tests" / "data" / "identification_cartesian.csv"
BLOCK = re.compile(r"(<!-- generated: (?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /generated: "
                   r"(?P=name) -->)", re.S)


# -- formatting ----------------------------------------------------------------------------------

def num(x: float, digits: int = 3, scale: float = 1.0) -> str:
    """``x`` to ``digits`` significant digits (trailing zeros kept: ``13.0``); ``0`` exactly;
    ``≈ 0`` for round-off, below :data:`ROUND_OFF` times ``max(1, scale)``."""
    x = float(x)
    if x == 0.0:
        return "0"
    if abs(x) < ROUND_OFF * max(1.0, scale):
        return "≈ 0"
    text = f"{x:#.{digits}g}"
    mantissa, _, exponent = text.partition("e")
    mantissa = mantissa.rstrip(".")
    return f"{mantissa}e{int(exponent)}" if exponent else mantissa


def fixed(x: float, decimals: int = 2) -> str:
    return f"{float(x):.{decimals}f}"


def vector(v, digits: int = 4) -> str:
    v = np.asarray(v, dtype=float)
    scale = float(np.abs(v).max()) if v.size else 1.0
    return "[" + ", ".join(num(x, digits, scale) for x in v) + "]"


def yes(flag: bool) -> str:
    return "yes" if flag else "**no**"


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def checklist(items: list[tuple[str, bool, str]]) -> str:
    """Numbered observations: the paper's claim, whether our numbers show it, the evidence."""
    return "\n".join(f"{i}. {claim} — **{'holds' if ok else 'does not hold'}**: {evidence}"
                     for i, (claim, ok, evidence) in enumerate(items, 1))


# -- the closed paths ([G] Sec. VI) ----------------------------------------------------------------

@dataclass(frozen=True)
class Loops:
    """One study at ``STEPS`` (``full``) and at ``STEPS // 2`` (``half``), label → LoopResult."""

    full: dict
    half: dict

    def ratio(self, label: str, quantity: str = "force_closure") -> float:
        a = abs(getattr(self.half[label], quantity))
        b = abs(getattr(self.full[label], quantity))
        return b / a if a > 0 else float("nan")

    def point(self, label: str) -> bool:
        return self.ratio(label) < POINT_RATIO


def skew_ratio(result) -> float:
    """The largest ``‖skew K_C‖_F / ‖K_C‖_F`` along the path."""
    K = result.K_cartesian
    skew = 0.5 * (K - np.swapaxes(K, -1, -2))
    return float((np.linalg.norm(skew, axis=(1, 2)) / np.linalg.norm(K, axis=(1, 2))).max())


def loop_rows(loops: Loops) -> list[list[str]]:
    rows = []
    for label, r in loops.full.items():
        rows.append([label, num(skew_ratio(r), 2), num(r.force_closure), fixed(loops.ratio(label)),
                     yes(loops.point(label)) if loops.point(label) else "no",
                     num(r.work_cartesian), num(r.work_joint)])
    return rows


LOOP_HEADER = ["case", "max ‖skew K_C‖/‖K_C‖", "force closure", "ratio at 2× steps",
               "point function", "W_cartesian (J)", "W_joint (J)"]


def work_gap(loops: Loops, label: str) -> tuple[float, float]:
    """``|W_cartesian − W_joint|`` at the full step count and its ratio at 2× steps."""
    full = abs(loops.full[label].work_cartesian - loops.full[label].work_joint)
    half = abs(loops.half[label].work_cartesian - loops.half[label].work_joint)
    return full, full / half if half > 0 else 0.0


def works_agree(loops: Loops, label: str, rtol: float = 0.01) -> bool:
    """Joint and Cartesian work agree: within ``rtol`` (of max(1 J, |W_joint|)), or their gap is
    the scheme's first-order error (it halves when the steps double)."""
    gap, ratio = work_gap(loops, label)
    return gap <= rtol * max(1.0, abs(loops.full[label].work_joint)) or ratio < POINT_RATIO


def gaps(loops: Loops, labels) -> str:
    return ", ".join(f"{c} {num(work_gap(loops, c)[0])} (ratio "
                     f"{fixed(work_gap(loops, c)[1])})" for c in labels)


def fig5_observations(lp: Loops) -> list[tuple[str, bool, str]]:
    f = lp.full
    w = {c: f[f"ECT K1 {c}"].work_cartesian for c in ("c1", "c2", "c3")}
    k1 = [label for label in f if " K1" in label]
    wj = [f[label].work_joint for label in k1]
    cct = [label for label in f if label.startswith("CCT")]
    return [
        ("CT K1 (symmetric K_C) does net work; CCT K1 closes force and work",
         not lp.point("CT K1") and abs(f["CT K1"].work_cartesian) > 1.0 and lp.point("CCT K1")
         and lp.ratio("CCT K1", "work_cartesian") < POINT_RATIO,
         f"CT K1 W = {num(f['CT K1'].work_cartesian)} J (ratio {fixed(lp.ratio('CT K1'))}); "
         f"CCT K1 W = {num(f['CCT K1'].work_cartesian)} J, force and work ratios "
         f"{fixed(lp.ratio('CCT K1'))} and {fixed(lp.ratio('CCT K1', 'work_cartesian'))}"),
        ("CCT K2 and ECT K1 give an asymmetric K_C whose force is a point function",
         all(lp.point(c) and skew_ratio(f[c]) > 1e-3 for c in ("CCT K2", "ECT K1 c1")),
         f"skew ratios {num(skew_ratio(f['CCT K2']), 2)} and {num(skew_ratio(f['ECT K1 c1']), 2)}"
         f", force ratios {fixed(lp.ratio('CCT K2'))} and {fixed(lp.ratio('ECT K1 c1'))}"),
        ("with ECT K1 the net work grows with |c|",
         abs(w["c1"]) < abs(w["c2"]) < abs(w["c3"]),
         f"W = {num(w['c1'])} : {num(w['c2'])} : {num(w['c3'])} J, i.e. 1 : "
         f"{fixed(w['c2'] / w['c1'])} : {fixed(w['c3'] / w['c1'])} for |c| in 1 : 2 : 3"),
        ("ECT K2 does not give a point function",
         not lp.point("ECT K2 c1"), f"force ratio {fixed(lp.ratio('ECT K2 c1'))}, closure "
         f"{num(f['ECT K2 c1'].force_closure)} N"),
        ("CCT K3 (exact) gives a point function, CCT K4 (not exact) does not",
         lp.point("CCT K3") and not lp.point("CCT K4"),
         f"force ratios {fixed(lp.ratio('CCT K3'))} and {fixed(lp.ratio('CCT K4'))}"),
        ("the joint work is one curve for every K1 case and equals the Cartesian work only "
         "under CCT (Proposition 3, for every K)",
         max(wj) - min(wj) < ROUND_OFF and all(works_agree(lp, c) for c in cct)
         and not any(works_agree(lp, c) for c in ("CT K1", "ECT K1 c1", "ECT K2 c1")),
         f"the joint work of the K1 cases spreads by {num(max(wj) - min(wj))} J; "
         f"|W_cartesian − W_joint| under CCT: {gaps(lp, cct)} J; under CT and ECT: "
         f"{gaps(lp, ('CT K1', 'ECT K1 c1', 'ECT K2 c1'))} J"),
    ]


def _net_work(lp: Loops, claim: str, works: str, closes: str) -> tuple[str, bool, str]:
    """CCT with ``works`` does net work; with ``closes`` the work vanishes with the step."""
    a, b = f"CCT {works}", f"CCT {closes}"
    ok = abs(lp.full[a].work_cartesian) > 1.0 and lp.ratio(b, "work_cartesian") < POINT_RATIO
    return (claim, ok, f"W({works}) = {num(lp.full[a].work_cartesian)} J; W({closes}) = "
            f"{num(lp.full[b].work_cartesian)} J, ratio {fixed(lp.ratio(b, 'work_cartesian'))}")


def fig7_observations(t3: Loops, se3: Loops, fig5: Loops) -> list[tuple[str, bool, str]]:
    f = se3.full
    cct = [label for label in f if label.startswith("CCT")]
    t3_same = all(t3.point(label) == fig5.point(label) for label in fig5.full)
    return [
        ("on T(3) the conclusions of Sec. VI-A hold", t3_same,
         "point functions exactly where the two-link arm has them: "
         + ", ".join(label for label in t3.full if t3.point(label))),
        ("exact K_θ (K1, K2, K3) under CCT: the wrench is a point function",
         all(se3.point(c) for c in ("CCT K1", "CCT K2", "CCT K3")),
         "ratios " + ", ".join(fixed(se3.ratio(c)) for c in ("CCT K1", "CCT K2", "CCT K3"))),
        _net_work(se3, "asymmetric K2 under CCT does net work (K1 does not)", "K2", "K1"),
        _net_work(se3, "symmetric but not exact K4 under CCT does net work (K3 does not)", "K4",
                  "K3"),
        ("CCT: joint and Cartesian work agree for every K (Proposition 3)",
         all(works_agree(se3, c) for c in cct),
         f"|W_cartesian − W_joint|: {gaps(se3, cct)} J, the scheme's first-order error"),
    ]


def stewart_rows(t3: Loops, se3: Loops) -> list[list[str]]:
    rows = []
    for label in se3.full:
        a, b = t3.full[label], se3.full[label]
        rows.append([label, num(a.force_closure), fixed(t3.ratio(label)), num(a.work_cartesian),
                     num(a.work_joint), num(b.force_closure), fixed(se3.ratio(label)),
                     num(b.work_cartesian), num(b.work_joint)])
    return rows


# -- identification ([G] Sec. VII-C, Tables IV–V) -----------------------------------------------

def matrix(M, digits: int = 5, decimals: int | None = None) -> str:
    """A LaTeX matrix; ``decimals`` prints fixed decimals (a paper's printed matrix)."""
    M = np.asarray(M, dtype=float)
    scale = float(np.abs(M).max())

    def entry(x):
        return f"{x:.{decimals}f}" if decimals is not None else num(x, digits, scale)

    return "\\(\\begin{bmatrix}" + r" \\ ".join(
        " & ".join(entry(x) for x in row) for row in M) + "\\end{bmatrix}\\)"


def table_iv_block() -> str:
    K, m0 = tables.TABLE_IV_K, tables.TABLE_IV_M0
    skew_gap = float(np.abs(0.5 * (K - K.T) - 0.5 * pin.skew(m0)).max())
    eig = np.linalg.eigvalsh(0.5 * (K + K.T))
    dm, dw = read_cartesian_csv(CARTESIAN_CSV)
    res = identify_rotational_stiffness(dm[:35], dw[:35], m0=m0)
    R_real = [project_rotation(tables.TABLE_IV_R0) @ pin.exp3(w) for w in dw[35:]]
    R_est = predict_orientation(tables.TABLE_IV_R0, res.K, dm[35:])
    held = [orientation_error(a, b) for a, b in zip(R_real, R_est, strict=True)]
    own_gap = float(np.abs(0.5 * (res.K - res.K.T) - 0.5 * pin.skew(m0)).max())
    rows = [
        ["\\(K_C^*\\), as printed", matrix(K, decimals=4), "the paper's result"],
        ["\\(\\tfrac12(K_C^* - K_C^{*T}) - \\tfrac12[m_0]\\)", f"largest entry {num(skew_gap)}",
         "(87): the skew part is \\(\\tfrac12[m_0]\\) to every printed digit (bound from the "
         "4-decimal rounding: 7.5e-5)"],
        ["eigenvalues of \\(K_{pd}\\) = sym \\(K_C^*\\)", vector(eig, 5), "N·m/rad"],
        ["\\(K_C\\) identified from 35 synthetic samples", matrix(res.K),
         f"`tests/data/identification_cartesian.csv` (drawn from \\(K_C^*\\), σ_m = 0.02 N·m, "
         f"σ_θ = 0.002 rad); ‖K − K*‖/‖K*‖ = {num(np.linalg.norm(res.K - K) / np.linalg.norm(K))}"],
        ["its skew part − \\(\\tfrac12[m_0]\\)", f"largest entry {num(own_gap)}",
         "exact by construction (93)"],
        ["its \\(K_{pd}\\) eigenvalues", vector(res.eigenvalues, 5), "SPD by construction"],
        ["held-out \\(E_\\theta\\) (94), 5 samples", vector(held, 2), "rad"],
    ]
    return table(["quantity", "value", "note"], rows)


def table_v_block() -> str:
    K = tables.TABLE_IV_K
    rows = []
    for n, dm, err in zip(tables.TABLE_V_ROWS, tables.TABLE_V_DM, tables.TABLE_V_ERRORS,
                          strict=True):
        rot = float(np.linalg.norm(np.linalg.solve(K, dm)))
        printed = "[" + ", ".join(f"{x:.4f}" for x in dm) + "]"
        rows.append([str(n), printed, f"{err:.4f}", num(rot, 4), f"{100 * err / rot:.0f} %"])
    return table(["Table V row", "Δm (N·m), printed", "E_θ (rad), printed",
                  "rotation ‖K*⁻¹Δm‖ (rad), ours", "E_θ / rotation"], rows)


def noise_block() -> str:
    rows = []
    for r in tables.rotational_noise_study(NOISE_LEVELS, n_trials=NOISE_TRIALS, rng=0):
        rows.append([num(r.sigma_torque) if r.sigma_torque else "0",
                     num(r.sigma_rotation) if r.sigma_rotation else "0",
                     num(r.relative_error), num(r.relative_error_unconstrained),
                     num(r.skew_violation_unconstrained), fixed(r.min_eigenvalue),
                     f"{r.heldout_error:.4f} / {r.heldout_error_max:.4f}"])
    return table(["σ_m (N·m)", "σ_θ (rad)", "‖K−K*‖/‖K*‖, SPD + skew (87)–(93)",
                  "same, plain least squares", "‖skew(K_LS) − ½[m0]‖_F", "min λ(K_pd)",
                  "held-out E_θ mean / max (rad)"], rows)


# -- PROMPT ([P]) ----------------------------------------------------------------------------------

def prompt_block() -> str:
    K = prompt_study.link_stiffness(prompt_study.solid_circular_section(0.03), "steel",
                                    prompt_study.L1)
    c = prompt_study.compare_prompt(prompt_study.wrist_arm(), (1.21, -1.09), K, -50.0)
    p = c.prompt
    rows = [
        ["[P] (1)", "link stiffness \\(K = \\mathrm{diag}(AE/L, 3EI_y/L^3, 3EI_z/L^3)\\)",
         vector(np.diag(p.k_x), 5)],
        ["[P] (5), (6)", "pivotal coefficients (column sums of K); constraint row",
         f"{vector(p.pivotal, 5)}; {vector(p.constraint, 5)}"],
        ["[P] (7)", "primer adapter h", num(p.h, 5)],
        ["(iii)", "deflection ΔX = [δx, δy, δφ] (m, m, rad)", vector(p.delta_x, 5)],
        ["(iv)", "force F = [K11 δx, F_y, K33 δφ]; F_v = ΣF", f"{vector(p.force, 5)}; "
         f"{num(p.f_v, 5)}"],
        ["[P] (8)", "complementary stiffness K_c (= [G]'s K_g (32))", matrix(p.k_complementary, 4)],
        ["[P] (4)", "joint stiffness \\(K_\\theta = K_c + J^T K J\\)", matrix(p.k_theta, 4)],
        ["[P] (3)", "τ = Jᵀ F", vector(p.tau, 5)],
        ["[P] (10)", "primer adapter h_θ and Δθ (rad)", f"{num(p.h_theta, 5)}; "
         f"{vector(p.delta_theta, 5)}"],
        ["[P] (9)", "residual \\(K_\\theta\\Delta\\theta - J^T F\\) before tuning",
         vector(p.residual, 4)],
        ["[P] Sec. 4", "tuners λ (sign as the goal (11) needs)", vector(p.tuners, 4)],
        ["[P] (11)", "torques \\(K_{\\theta T}\\Delta\\theta\\) (= Jᵀ F)", vector(p.torque, 5)],
        ["direct", "ΔX = K⁻¹ F of [P] (1) with the payload alone", vector(c.delta_x_direct, 5)],
        ["direct", "Δθ of [P] (9) with the CCT joint stiffness \\(J^T K J + K_g\\)",
         vector(c.delta_theta_cct, 4)],
    ]
    return table(["equation", "quantity", "value"], rows)


def prompt_table_block() -> str:
    rows = prompt_study.comparison_table(prompt_study.DEFAULT_THETA)
    return prompt_study.format_comparison_table(rows)


# -- the page ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Numbers:
    """Everything the page shows (the test asserts the paper's numbers on it too)."""

    fig5: Loops
    t3: Loops
    se3: Loops
    fig8: tuple[float, float]   # the skew-wrench difference at STEPS and STEPS // 2


def compute(steps: int = STEPS) -> Numbers:
    half = steps // 2
    fig5 = Loops(studies.fig5_study(steps), studies.fig5_study(half))
    t3 = Loops(studies.fig7_study("t3", steps), studies.fig7_study("t3", half))
    se3 = Loops(studies.fig7_study("se3", steps), studies.fig7_study("se3", half))
    fig8 = (studies.wrench_from_skew_path(se3.full["CCT K1"])[1],
            studies.wrench_from_skew_path(se3.half["CCT K1"])[1])
    return Numbers(fig5, t3, se3, fig8)


def blocks(n: Numbers) -> dict[str, str]:
    d_full, d_half = n.fig8
    fig8 = table(
        ["steps", "largest ‖F_skew − F_integrated‖ / largest ‖F‖"],
        [[str(n.se3.full["CCT K1"].steps), num(d_full, 2)],
         [str(n.se3.half["CCT K1"].steps), num(d_half, 2)]])
    fig8 += (f"\n\nThe difference shrinks with the step (ratio {fixed(d_full / d_half)} at 2× "
             "steps): it is the discretisation error of the integrated wrench (79a), not of "
             "the identity (44), which holds at every point to round-off.")
    return {
        "steps": f"Closed paths: **{STEPS} steps** (the paper's), ratios against **{STEPS // 2}**"
                 f"; identification noise study: **{NOISE_TRIALS} trials** per level, seed 0. "
                 "≈ 0 marks round-off: below 1e-9 (times the largest entry, in a vector or a "
                 "matrix).",
        "fig5-table": table(LOOP_HEADER, loop_rows(n.fig5)),
        "fig5-observations": checklist(fig5_observations(n.fig5)),
        "fig7-table": table(["case", "T(3) ‖ΔF‖", "ratio", "T(3) W_cart (J)", "T(3) W_joint (J)",
                             "SE(3) ‖ΔF‖", "ratio", "SE(3) W_cart (J)", "SE(3) W_joint (J)"],
                            stewart_rows(n.t3, n.se3)),
        "fig7-observations": checklist(fig7_observations(n.t3, n.se3, n.fig5)),
        "fig8": fig8,
        "table-iv": table_iv_block(),
        "table-v": table_v_block(),
        "noise": noise_block(),
        "prompt-steps": prompt_block(),
        "prompt-table": prompt_table_block(),
    }


def render(text: str, generated: dict[str, str]) -> str:
    """``text`` with the body of every generated block replaced; every block must be known and
    every generated block must appear on the page."""
    seen = set()

    def fill(m: re.Match) -> str:
        name = m.group("name")
        if name not in generated:
            raise KeyError(f"docs/reproductions.md has an unknown generated block {name!r}")
        seen.add(name)
        return m.group(1) + generated[name].rstrip("\n") + "\n" + m.group(4)

    out = BLOCK.sub(fill, text)
    missing = set(generated) - seen
    if missing:
        raise KeyError(f"docs/reproductions.md lacks the generated blocks {sorted(missing)}")
    return out


def draw_figures(n: Numbers, folder: Path = ROOT / "docs") -> list[Path]:
    """Redraw the closed-path figures with :func:`stiffness_pin.plots.plot_loops`."""
    from stiffness_pin.plots import plot_loops

    r8 = n.se3.full["CCT K1"]
    rec, _ = studies.wrench_from_skew_path(r8)
    jobs = [("fig5.png", n.fig5.full, 0, "fx", None, "τ0 = [10, 20] N·m"),
            ("fig7_t3.png", n.t3.full, 0, "fx", None, "10 N per leg at the start"),
            ("fig7_se3.png", n.se3.full, 5, "mz", None, "10 N per leg at the start"),
            ("fig8.png", {"CCT K1": r8}, 5, "mz", {"CCT K1": rec}, "10 N per leg at the start")]
    paths = []
    for name, results, idx, comp, fig8, load in jobs:
        path = folder / name
        plot_loops(results, idx, comp, path, fig8=fig8, load=load)
        paths.append(path)
    return paths


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="exit 1 when the page is not up to date")
    ap.add_argument("--figures", action="store_true", help="also redraw the closed-path figures")
    args = ap.parse_args(argv)
    numbers = compute()
    text = PAGE.read_text(encoding="utf-8")
    new = render(text, blocks(numbers))
    if args.check:
        if new != text:
            print("docs/reproductions.md is not up to date: run python docs/scripts/"
                  "reproductions.py", file=sys.stderr)
            return 1
    elif new != text:
        PAGE.write_text(new, encoding="utf-8")
        print(f"wrote {PAGE.relative_to(ROOT)}")
    if args.figures:
        for path in draw_figures(numbers):
            print(f"wrote {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
