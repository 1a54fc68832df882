"""The figures: rendered headless (Agg), valid PNG files, and the numbers behind the artists are
the computed ones (line and marker coordinates, colour arrays), never pixels.

Tolerances: the artists hold the arrays they were given (float64 through matplotlib), so the
coordinates match to rounding of the world transformation (~1e-15 m); 1e-12 leaves margin.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import stiffness_pin as sp
from stiffness_pin.cli.app import main
from stiffness_pin.workspace import GridAxis, grid_theta, sample_theta, stiffness_map

pytest.importorskip("matplotlib")

from stiffness_pin.plots import plot_loops, plot_stiffness, plot_workspace_map  # noqa: E402

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
WEIGHT = np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])


def assert_png(path):
    import matplotlib.image

    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC and b"IEND" in data[-12:]
    img = matplotlib.image.imread(path)
    assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100


def by_gid(ax, gid):
    found = [a for a in ax.get_children() if a.get_gid() == gid]
    assert len(found) == 1, f"{gid}: {len(found)} artists"
    return found[0]


@pytest.fixture(scope="module")
def ur5():
    return sp.load_robot("ur5")


def test_the_backend_is_headless_and_the_module_is_lazy():
    code = ("import sys, stiffness_pin.plots, stiffness_pin.cli.app; "
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"  # imported only when a figure is drawn
    from stiffness_pin.plots import require_matplotlib

    require_matplotlib()
    import matplotlib

    assert matplotlib.get_backend().lower() == "agg"


def test_stiffness_figure_draws_the_computed_ellipsoid_and_screws(ur5, tmp_path):
    res = sp.cartesian_stiffness(ur5, ur5.q0, ur5.nominal_stiffness, WEIGHT)  # world_aligned
    e = sp.eigenscrews(res.K)
    png = tmp_path / "ur5.png"
    fig = plot_stiffness(ur5, ur5.q0, res.principal_stiffnesses, res.principal_directions,
                         frame="body", screw_points=e.point,
                         screw_directions=e.direction, screw_pitches=e.pitch, load="50 N down",
                         path=png, scale=1e-7)
    assert_png(png)
    ax = fig.axes[0]
    M = ur5.tip_placement(ur5.q0)
    p, R = M.translation, M.rotation
    for i in range(3):  # semi-axis scale · k_i along the principal direction, in world axes
        xs, ys, zs = by_gid(ax, f"principal axis {i}").get_data_3d()
        half = 1e-7 * res.principal_stiffnesses[i] * (R @ res.principal_directions[:, i])
        np.testing.assert_allclose(np.c_[xs, ys, zs], [p - half, p + half], atol=1e-12)
    for i in range(6):  # each eigenscrew segment lies on its axis: point and direction in world
        xs, ys, zs = by_gid(ax, f"eigenscrew {i}").get_data_3d()
        a, b = np.array([xs[0], ys[0], zs[0]]), np.array([xs[1], ys[1], zs[1]])
        d, P = R @ e.direction[i], p + R @ e.point[i]
        assert np.linalg.norm(np.cross(b - a, d)) < 1e-12 * np.linalg.norm(b - a)
        assert np.linalg.norm(np.cross(a - P, d)) < 1e-12
    # the links run through Pinocchio's joint placements to the tip
    xs, ys, zs = by_gid(ax, "links").get_data_3d()
    np.testing.assert_allclose([xs[-1], ys[-1], zs[-1]], ur5.tip_position(ur5.q0), atol=1e-15)
    assert len(xs) == ur5.nv + 2  # the world origin, six joints, the tip
    title = ax.get_title()
    assert "ur5" in title and "50 N down" in title and "CCT" in title
    assert "(N/m)" in fig.axes[1].get_ylabel()  # the colour bar, with its unit
    assert all(u in ax.get_xlabel() + ax.get_ylabel() + ax.get_zlabel() for u in ("x (m)",
                                                                                   "z (m)"))


def test_workspace_scatter_colours_the_tips_by_k_min_and_marks_the_softest(ur5, tmp_path):
    wm = stiffness_map(ur5, sample_theta(ur5, 300, 1), ur5.nominal_stiffness, WEIGHT,
                       wrench_frame="world_aligned")
    png = tmp_path / "map.png"
    fig = plot_workspace_map(wm, "k_min", png)
    assert_png(png)
    ax = fig.axes[0]
    ok = ~wm.singular
    sc = by_gid(ax, "samples")
    np.testing.assert_array_equal(np.asarray(sc.get_array()), wm.k_min[ok])
    np.testing.assert_allclose(np.column_stack(sc._offsets3d), wm.tip_position[ok], atol=1e-15)
    soft = by_gid(ax, "softest")
    idx = np.argsort(np.where(ok, wm.k_min, np.inf))[:5]
    np.testing.assert_allclose(np.column_stack(soft._offsets3d), wm.tip_position[idx],
                               atol=1e-15)
    assert "k_min" in fig.axes[1].get_ylabel() and "(N/m)" in fig.axes[1].get_ylabel()
    assert "ur5" in ax.get_title() and "CCT" in ax.get_title() and "-50" in ax.get_title()
    fig = plot_workspace_map(wm, "deflection")  # --color deflection
    np.testing.assert_allclose(np.asarray(by_gid(fig.axes[0], "samples").get_array()),
                               wm.deflection_mm[ok], rtol=1e-15)
    assert "(mm)" in fig.axes[1].get_ylabel()
    with pytest.raises(sp.InvalidInputError, match="color must be one of"):
        plot_workspace_map(wm, "stiffness")


def test_workspace_heat_map_over_a_two_joint_grid(ur5):
    axes = [GridAxis("shoulder_lift_joint", -2.0, 0.0, 7), GridAxis("elbow_joint", -2.0, 2.0, 9)]
    wm = stiffness_map(ur5, grid_theta(ur5, axes), ur5.nominal_stiffness, WEIGHT,
                       wrench_frame="world_aligned")
    grid = [(a.joint, np.linspace(a.lower, a.upper, a.count), "rad") for a in axes]
    fig = plot_workspace_map(wm, "k_min", grid=grid)
    ax = fig.axes[0]
    Z = np.asarray(by_gid(ax, "heatmap").get_array()).reshape(7, 9)
    np.testing.assert_array_equal(Z, np.where(wm.singular, np.nan, wm.k_min).reshape(7, 9))
    i, j = np.unravel_index(np.nanargmin(np.where(wm.singular, np.nan, wm.k_min)), (7, 9))
    x, y = by_gid(ax, "softest").get_data()
    assert (x[0], y[0]) == (grid[1][1][j], grid[0][1][i])
    assert ax.get_xlabel() == "elbow_joint (rad)" and ax.get_ylabel() == "shoulder_lift_joint (rad)"


def test_loop_figure_plots_the_integrated_force_and_work(tmp_path):
    runs = {"CCT K1": sp.studies.two_link_loop("K1", mapping="cct", steps=360),
            "CT K1": sp.studies.two_link_loop("K1", mapping="ct", steps=360)}
    png = tmp_path / "loop.png"
    fig = plot_loops(runs, 0, "fx", png, load="τ0 = [10, 20]")
    assert_png(png)
    ax_f, ax_w = fig.axes
    for label, r in runs.items():
        x, y = by_gid(ax_f, f"force {label}").get_data()
        np.testing.assert_allclose(x, np.rad2deg(r.alpha), rtol=1e-15)
        np.testing.assert_array_equal(y, r.force[:, 0])
        np.testing.assert_array_equal(by_gid(ax_w, f"work {label}").get_data()[1], r.W_cartesian)
    np.testing.assert_array_equal(by_gid(ax_w, "joint work K1").get_data()[1],
                                  runs["CCT K1"].W_joint)
    assert ax_f.get_ylabel() == "fx (N)" and ax_w.get_ylabel() == "W (J)"
    assert "two-link" in fig._suptitle.get_text() and "τ0" in fig._suptitle.get_text()


# -- the commands ----------------------------------------------------------------------------

def test_analyze_and_map_write_their_pngs(tmp_path, capsys):
    png = tmp_path / "a.png"
    assert main(["analyze", "ur5", "--wrench", "0,0,-50,0,0,0", "--plot", str(png)]) == 0
    assert_png(png)
    assert capsys.readouterr().out.rstrip().endswith(f"wrote {png}")
    grid = tmp_path / "g.png"
    assert main(["map", "ur5", "--grid", "shoulder_lift_joint=-2:0:5", "--grid",
                 "elbow_joint=-2:2:6", "--wrench", "0,0,-50,0,0,0", "-o", "-", "--quiet",
                 "--plot", str(grid), "--color", "deflection"]) == 0
    assert_png(grid)
    cap = capsys.readouterr()  # -o -: the CSV on standard output, the summary on stderr
    assert cap.out.startswith("sample,") and len(cap.out.splitlines()) == 1 + 5 * 6
    assert f"wrote the CSV to standard output, {grid}" in cap.err


@pytest.mark.parametrize("argv", [["analyze", "ur5"], ["map", "ur5", "-n", "10", "-o", "-"]])
def test_plot_without_matplotlib_says_so_and_writes_nothing(argv, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    png = tmp_path / "x.png"
    assert main([*argv, "--plot", str(png)]) == 1
    err = capsys.readouterr().err
    assert "matplotlib" in err and "pip install" in err and len(err.strip().splitlines()) == 1
    assert not png.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv", [["analyze", "ur5"], ["map", "ur5", "-n", "10", "-o", "-"]])
def test_plot_needs_a_png_name(argv, tmp_path, capsys):
    assert main([*argv, "--plot", str(tmp_path / "x.pdf")]) == 2
    assert "--plot: expected a .png file name" in capsys.readouterr().err


# -- issue 22 item 11: titles inside the figure, the chain inside the axes, readable ellipsoids --

def _inside(inner, outer) -> bool:
    return (inner.x0 >= outer.x0 - 0.5 and inner.x1 <= outer.x1 + 0.5
            and inner.y0 >= outer.y0 - 0.5 and inner.y1 <= outer.y1 + 0.5)


@pytest.mark.parametrize(("name", "tip", "space"), [
    ("erd:tiago/tiago", "hand_tool_link", "translation"),
    ("erd:g1/g1_29dof_rev_1_0", "left_rubber_hand", "se3"),
    ("erd:baxter/baxter", "l_gripper_l_finger_tip", "se3"),
])
def test_long_titles_stay_in_the_figure_and_the_chain_in_the_axes(name, tip, space):
    from mpl_toolkits.mplot3d import proj3d

    from stiffness_pin.plots.stiffness import chain_placements

    r = sp.load_robot(name, tip=tip)
    res = sp.cartesian_stiffness(r, r.q0, 1e4, space=space)
    e = sp.eigenscrews(res.K) if space == "se3" else None
    fig = plot_stiffness(r, r.q0, res.principal_stiffnesses, res.principal_directions,
                         frame=res.frame, screw_points=None if e is None else e.point,
                         screw_directions=None if e is None else e.direction,
                         screw_pitches=None if e is None else e.pitch,
                         load="[0, 0, -50, 0, 0, 0] N, N·m (world_aligned)")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    ax = fig.axes[0]
    for text in [ax.title, *fig.texts, ax.get_legend()]:  # the renderer's extents of the text
        assert _inside(text.get_window_extent(renderer), fig.bbox)
    assert f"tip {tip}" in ax.get_title().replace("\n", " ")
    # the chain's points, projected as drawn, lie inside the axes' box
    pts = np.array([M.translation for M in chain_placements(r, r.q0)])
    x, y, _ = proj3d.proj_transform(*pts.T, ax.get_proj())
    disp = ax.transData.transform(np.column_stack([x, y]))
    bb = ax.bbox
    assert np.all((disp[:, 0] >= bb.x0) & (disp[:, 0] <= bb.x1)
                  & (disp[:, 1] >= bb.y0) & (disp[:, 1] <= bb.y1))
    for lo_hi, c in zip((ax.get_xlim(), ax.get_ylim(), ax.get_zlim()), pts.T, strict=True):
        assert lo_hi[0] <= c.min() and c.max() <= lo_hi[1]
    # eigenscrews named only where they are drawn (se3), never in translation space
    assert ("eigenscrews" in ax.get_title()) == (space == "se3")


def test_an_ellipsoid_of_very_different_stiffnesses_is_drawn_on_a_stated_log_scale(ur5):
    from stiffness_pin.plots.stiffness import semi_axes

    k = np.array([1e2, 1e4, 1e6])  # four decades: a linear drawing is a needle (1e-4 : 1)
    U = np.eye(3)
    fig = plot_stiffness(ur5, ur5.q0, k, U, frame="world_aligned")
    ax = fig.axes[0]
    p = ur5.tip_position(ur5.q0)
    lengths = []
    for i in range(3):
        xs, ys, zs = by_gid(ax, f"principal axis {i}").get_data_3d()
        lengths.append(0.5 * np.linalg.norm(np.array([xs[1], ys[1], zs[1]])
                                            - np.array([xs[0], ys[0], zs[0]])))
        np.testing.assert_allclose(0.5 * (np.array([xs[0], ys[0], zs[0]])
                                          + np.array([xs[1], ys[1], zs[1]])), p, atol=1e-12)
    lengths = np.array(lengths)
    # 1 + log10(k / k_min) over 1 + log10(k_max / k_min): 1/5, 3/5, 1 of the largest
    np.testing.assert_allclose(lengths / lengths.max(), [0.2, 0.6, 1.0], rtol=1e-12)
    a, words = semi_axes(k, float(lengths.max()))
    np.testing.assert_allclose(a, lengths, rtol=1e-12)
    assert "log scale" in ax.get_title() and "per decade" in ax.get_title()
    # within a decade the drawing stays proportional, and says so
    a, words = semi_axes([2e4, 5e4, 1e5], 0.3)
    np.testing.assert_allclose(a, [0.06, 0.15, 0.3], rtol=1e-12)
    assert words == "semi-axis 3e-06 m per N/m"


def test_analyze_prints_what_it_wrote_and_dash_is_standard_output(tmp_path, capsys):
    png, out = tmp_path / "a.png", tmp_path / "a.txt"
    assert main(["analyze", "ur5", "--plot", str(png), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert printed.rstrip().splitlines()[-1] == f"wrote {out}, {png}"
    assert out.read_text(encoding="utf-8") in printed  # the file holds the report, not the line
    assert main(["analyze", "ur5", "-o", str(out), "--format", "json"]) == 0
    assert capsys.readouterr().err == ""  # a success leaves stderr empty (the signal contract)
    assert main(["analyze", "ur5", "-o", "-", "--format", "json"]) == 0
    cap = capsys.readouterr()
    assert cap.out.lstrip().startswith("{") and "wrote" not in cap.out + cap.err
    assert not (tmp_path / "-").exists() and not Path("-").exists()
