"""Rolling resistance on a plane: stopping distance and time, sliding start, static incline (docs/physics.md §9.5)."""

import math

import numpy as np
import pytest

G = 9.81


def _roll_until_stop(sim, chunk=10, t_max=0.4):
    """Advance until v_x ≤ 0; returns (distance [m], time [s]) from the start."""
    s = sim.solver
    s.setup()
    x0 = float(sim.state.x.numpy()[0, 0])
    while s.time < t_max:
        s.advance(chunk)
        v = sim.state.v.numpy()[0]
        if v[0] <= 0:
            return float(sim.state.x.numpy()[0, 0]) - x0, s.time
    raise AssertionError("the grain did not stop")


@pytest.mark.parametrize("model", ["epsd2", "cdt"])
def test_pure_rolling_stops_at_closed_form(build, scene, device, model):
    """Pure rolling start: s = 7v₀²/(10μ_r g) = 3.568 mm and t = 7v₀/(5μ_r g) = 0.1427 s, to 0.1 % (t to a chunk)."""
    v0, mu_r = 0.05, 0.05
    s, t = _roll_until_stop(build(scene("rolling_on_plane.yaml", f"contact.rolling_model={model}"), device))
    assert s == pytest.approx(7 * v0**2 / (10 * mu_r * G), rel=1e-3)
    assert t == pytest.approx(7 * v0 / (5 * mu_r * G), abs=1e-4 + 1e-3 * 0.1427)


@pytest.mark.parametrize("model", ["epsd2", "cdt"])
def test_sliding_start_then_rolling(build, scene, device, model):
    """Sliding start (ω₀ = 0, μ = 0.5, μ_r = 0.05, v₀ = 0.1 m/s): 7.371 mm in 0.2039 s, to 0.1 %."""
    v0, mu, mu_r = 0.1, 0.5, 0.05
    t_s = v0 / (G * (3.5 * mu - 2.5 * mu_r))
    v_s = v0 - mu * G * t_s
    total = v0 * t_s - 0.5 * mu * G * t_s**2 + 7 * v_s**2 / (10 * mu_r * G)
    assert total == pytest.approx(7.371e-3, rel=1e-3)
    sc = scene("rolling_on_plane.yaml", f"contact.rolling_model={model}", "grains.inline.0.velocity=[0.1, 0.0, 0.0]",
               "grains.inline.0.angular_velocity=[0.0, 0.0, 0.0]")
    s, t = _roll_until_stop(build(sc, device))
    assert s == pytest.approx(total, rel=1e-3)
    assert t == pytest.approx(t_s + 7 * v_s / (5 * mu_r * G), rel=1e-3)


@pytest.mark.parametrize("ratio,holds", [(0.9, True), (1.1, False)])
def test_epsd2_static_incline(build, scene, device, ratio, holds):
    """EPSD2 on a slope of tan α = 0.9 μ_r holds (drift < 1 µm in 0.1 s); at 1.1 μ_r the grain rolls away."""
    mu_r = 0.05
    alpha = math.atan(ratio * mu_r)
    gravity = [G * math.sin(alpha), 0.0, -G * math.cos(alpha)]
    sc = scene("rolling_on_plane.yaml", f"gravity={gravity}", "grains.inline.0.velocity=[0.0, 0.0, 0.0]",
               "grains.inline.0.angular_velocity=[0.0, 0.0, 0.0]")
    sim = build(sc, device)
    sim.solver.setup()
    sim.solver.advance(2000)  # settle the elastic transient (0.02 s)
    x1 = float(sim.state.x.numpy()[0, 0])
    sim.solver.advance(10000)  # 0.1 s
    drift = float(sim.state.x.numpy()[0, 0]) - x1
    if holds:
        assert abs(drift) < 1e-6
    else:
        # rolling under the net torque: a = (5/7) g (sin α − μ_r cos α)
        a = 5 / 7 * G * (math.sin(alpha) - mu_r * math.cos(alpha))
        assert drift > 0.5 * 0.5 * a * 0.1**2


def test_cdt_jitters_and_epsd2_rests(build, scene, device):
    """After stopping, CDT's torque flips sign nearly every step (jitter, §4.2); EPSD2's spring does not, and the
    grain stays put (drift < 1 µm over 0.03 s)."""
    flips, drift = {}, {}
    for model in ("epsd2", "cdt"):
        sim = build(scene("rolling_on_plane.yaml", f"contact.rolling_model={model}"), device)
        sim.solver.advance(17000)  # 0.17 s, past the stop at 0.1427 s
        x0 = float(sim.state.x.numpy()[0, 0])
        signs = []
        for _ in range(40):
            sim.solver.advance(1)
            signs.append(np.sign(sim.state.t.numpy()[0, 1]))
        sim.solver.advance(3000)
        drift[model] = abs(float(sim.state.x.numpy()[0, 0]) - x0)
        flips[model] = int(np.sum(np.diff(signs) != 0))
    assert flips["cdt"] >= 20
    assert flips["epsd2"] <= 4
    assert drift["epsd2"] < 1e-6
