"""demwarp.plot draws each of the study's figure types from synthetic measures (and the result reader feeds it)."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from demwarp import analysis, plot
from demwarp.results import Trajectory


def _table():
    rows = []
    for phi in (0.554, 0.600):
        for h in (0.075, 0.25, 0.5, 1.0):
            delta = 0.01 * h ** (1 / 3) / phi**4.5 * 0.554**4.5
            rows.append({"drop_height": h, "packing_fraction": phi, "penetration_depth": delta,
                         "crater_diameter": 0.05 * h**0.25, "peak_deceleration": 300 * h})
    return rows


def _trajectory(scale=1.0):
    t = np.linspace(0, 0.04, 400)
    v = -3.0 * scale * np.cos(np.pi * t / 0.05) * np.exp(-t / 0.01)
    return Trajectory(time=t, depth=np.cumsum(-v) * (t[1] - t[0]), velocity_y=v, deceleration=np.gradient(v, t),
                      position=np.zeros((400, 3)), velocity=np.zeros((400, 3)), angular_velocity=np.zeros((400, 3)),
                      force=np.zeros((400, 3)))


def test_morphology_and_collapse():
    fig = plot.morphology(_table(), grain_density=2600, projectile_density=7865, projectile_diameter=0.015)
    a, b = fig.axes[:2]
    assert len(a.lines) == 3 and len(b.lines) == 4  # two φ series + correlations
    _x, y = a.lines[0].get_data()
    assert np.allclose(y, 0.05 * np.array([0.075, 0.25, 0.5, 1.0]) ** 0.25 * 1e3)  # mm
    fig = plot.depth_collapse(_table())
    ys = [line.get_data()[1] for line in fig.axes[0].lines]
    assert np.allclose(ys[0], ys[1])  # the synthetic δ ∝ φ^{-9/2} collapses exactly


def test_dynamics_figures():
    trs = [_trajectory(1.0), _trajectory(0.7)]
    fig = plot.deceleration(trs, ["h = 1", "h = 0.5"], drop_heights=[1.0, 0.5], peaks=[600.0, 300.0])
    assert len(fig.axes[0].lines) == 2 and len(fig.axes[1].lines) == 2
    fig = plot.velocity(trs, ["a", "b"])
    assert len(fig.axes[0].child_axes) == 1  # the rebound inset
    fig = plot.friction_cases(trs, ["frictionless", "frictional"])
    assert fig.axes[0].yaxis_inverted()


def test_temperature_spin_and_top_view():
    rng = np.random.default_rng(0)
    x = rng.uniform(-0.01, 0.01, (4000, 3))
    v = rng.normal(0, 0.1, (4000, 3))
    s = analysis.temperature_slice(x, v, 0.002, axis=1, at=0.0, thickness=0.004)
    fig = plot.temperature_snapshots([s, s], [0.001, 0.002], _trajectory())
    assert len(fig.axes) >= 3
    table = {"spin_ratio": [0.1, 0.5, 1.0, 2.0] * 2, "penetration_depth": np.linspace(0.01, 0.02, 8),
             "revolution_angle": np.linspace(0, 300, 8), "spin_axis_label": ["vertical"] * 4 + ["horizontal"] * 4}
    fig = plot.spin(table)
    assert len(fig.axes[0].lines) == 2 and len(fig.axes[1].lines) == 2
    mx, my, h = np.arange(3.0), np.arange(3.0), np.ones((3, 3))
    fig = plot.crater_top_view(mx, my, h, surface_height=1.0)
    assert fig.axes[0].collections[0].get_array().max() == pytest.approx(0.0)


def test_heap_figure_of_a_cone():
    """A cone of grains at 30°: the heap figure draws its surface and the measured angle's line."""
    rng = np.random.default_rng(3)
    n = 6000
    rho = 0.02 * np.sqrt(rng.uniform(0, 1, n))
    phi = rng.uniform(0, 2 * np.pi, n)
    z = np.maximum(0.0005, (0.02 - rho) * np.tan(np.radians(30.0))) * rng.uniform(0.0, 1.0, n) ** 0.05
    x = np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])
    r = np.full(n, 0.0005)
    from demwarp.config import Container

    m = analysis.angle_of_repose(x, r, Container(shape="floor", material="-"), cell=0.001)
    fig = plot.heap(x, r, cell=0.001, measures=m)
    assert "angle of repose" in fig.axes[0].get_title() and len(fig.axes[0].lines) == 2


def test_realisations_pool_into_one_point_with_their_range():
    """Off-axis repeats of an impact (one drop height) become one point at their mean with their range as the bar;
    a case run once has no bar; a NaN measure (a superseded one) is left out, not averaged in."""
    x, y, lo, hi, n = plot.realisation_means([1.0, 1.2, 2.0, 3.0], [10.0, 14.0, 20.0, np.nan], [0.1, 0.1, 0.5, 1.0])
    assert list(n) == [2, 1] and np.allclose(x, [1.1, 2.0]) and np.allclose(y, [12.0, 20.0])
    assert np.allclose(lo, [2.0, 0.0]) and np.allclose(hi, [2.0, 0.0])
    rows = _table() + [{**r, "crater_diameter": r["crater_diameter"] * 1.1} for r in _table()[:4]]
    fig = plot.morphology(rows, grain_density=2600, projectile_density=7865, projectile_diameter=0.015)
    _x, y = fig.axes[0].containers[0].lines[0].get_data()
    assert np.allclose(y, 1.05 * 0.05 * np.array([0.075, 0.25, 0.5, 1.0]) ** 0.25 * 1e3)  # the two realisations' mean
    assert len(fig.axes) == 3  # (c): δ against V_p
    table = {"spin_ratio": [0.0, 0.0, 0.5, 2.0], "penetration_depth": [0.016, 0.018, 0.017, 0.02],
             "crater_diameter": [0.035, 0.037, 0.036, 0.041], "revolution_angle": [0.0, 0.0, 100.0, 400.0]}
    fig = plot.spin(table)
    assert [ax.get_title()[:3] for ax in fig.axes] == ["(a)", "(b)", "(c)"]
    _x, y = fig.axes[0].lines[0].get_data()
    assert np.allclose(y, [36.0, 36.0, 41.0])  # D_c at K = 0 pooled over its two runs


def test_velocity_figure_with_the_stopping_times():
    """Fig. 5(b): t_c against V_p, the two runs at one height pooled, with t_o as a line."""
    stops = [{"drop_height": 0.1, "final_stop_time": 0.036}, {"drop_height": 0.1, "final_stop_time": 0.040},
             {"drop_height": 0.5, "final_stop_time": 0.038}]
    fig = plot.velocity([_trajectory()], ["h = 0.1"], stops=stops, t_o=0.0365)
    x, y = fig.axes[1].containers[0].lines[0].get_data()
    assert np.allclose(x, np.sqrt(2 * 9.81 * np.array([0.1, 0.5]))) and np.allclose(y, [38.0, 38.0])
    assert fig.axes[1].lines[-1].get_ydata()[0] == pytest.approx(36.5)
