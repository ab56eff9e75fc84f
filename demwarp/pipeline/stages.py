"""The stages of a scene (docs/design.md §2): each a function of the runner, which owns model, state and solver.

Stages ask the runner to advance and read the state; they never launch a kernel. Each returns a
:class:`demwarp.pipeline.runner.StageRecord` (written to ``/stages/<nn>_<kind>``).
"""

from __future__ import annotations

import logging

import numpy as np

from .. import analysis
from ..core.model import StageNeeds, floor_gap
from ..core.simulation import remove_grains
from ..errors import ConfigError
from ..io import schema
from .lab_stages import LAB_STAGES

log = logging.getLogger(__name__)


def _steps(runner, seconds):
    return max(1, int(round(seconds / runner.sim.model.time_step)))


def stage_run(runner, stage, index):
    """``run``: plain integration for ``stage.time`` seconds (rounded to whole steps) or ``stage.steps``."""
    steps = stage.steps if stage.steps is not None else _steps(runner, stage.time)
    wall = runner.advance(steps - runner.stage_steps_done(), f"run[{index}]")
    return runner.record(f"{index:02d}_run", runner.stage_steps_done(), runner.stage_t_start(), wall)


def stage_settle(runner, stage, index):
    """``settle``: gravity on, until the kinetic energy per grain is below the threshold or ``max_time``.

    The optional ``friction``/``rolling_friction`` replace μ/μ_r of every pair meanwhile. Records the
    final kinetic energy per grain [J], whether the threshold was reached, and the bulk packing
    fraction below the top of the highest grain.
    """
    solver = runner.solver
    n = max(1, runner.sim.state.grain_count)
    solver.override_friction(stage.friction, stage.rolling_friction)
    reached = {"value": False}

    def energy(obs):
        return obs.kinetic_translational if stage.energy == "translational" else obs.kinetic_energy

    def settled(obs):
        reached["value"] = energy(obs) / n < stage.kinetic_energy_per_grain
        return reached["value"]

    try:
        wall = runner.advance(_steps(runner, stage.max_time) - runner.stage_steps_done(), f"settle[{index}]",
                              stop=settled, check_steps=_steps(runner, stage.check_every))
    finally:
        solver.restore_friction()
    obs = solver.observables()
    if not reached["value"]:
        log.warning("settle: %s kinetic energy per grain %.3g J is still above %.3g J after max_time = %g s",
                    stage.energy, energy(obs) / n, stage.kinetic_energy_per_grain, stage.max_time)
    info = {"kinetic_energy_per_grain": obs.kinetic_energy / n, "settled": bool(reached["value"])}
    if stage.energy == "translational":
        info["translational_energy_per_grain"] = obs.kinetic_translational / n
    c = runner.sim.scene.container
    if c.shape in ("cylinder", "box") and runner.sim.state.grain_count:
        h = runner.sim.state.to_host(("x", "radius"))
        top = float(np.max(h["x"][:, 2] + h["radius"]))
        info["packing_fraction_below_top"] = analysis.bulk_packing_fraction(h["radius"], c, top)
    steps = runner.stage_steps_done()
    log.info("settle: %d steps, t = %.4g s, kinetic energy per grain %.3g J%s", steps, solver.time,
             info["kinetic_energy_per_grain"], "" if reached["value"] else " (max_time reached)")
    return runner.record(f"{index:02d}_settle", steps, runner.stage_t_start(), wall, **info)


def stage_trim(runner, stage, index):
    """``trim``: delete every grain whose centre is above the flat-surface height (docs/physics.md §12.3 reading:
    the lowest height that gives a horizontal surface); records ``surface_height`` [m], the number removed,
    and the bulk and core packing fractions of the trimmed bed."""
    import time

    t_wall = time.perf_counter()
    sim = runner.sim
    scene = sim.scene
    d_max = 2 * sim.model.radius_max
    cell = stage.cell if stage.cell is not None else 2 * d_max
    margin = stage.wall_margin if stage.wall_margin is not None else d_max
    h = sim.state.to_host(("x", "radius"))
    try:
        height = analysis.flat_surface_height(h["x"], h["radius"], scene.container, cell, margin)
    except ValueError as exc:
        raise ConfigError([(scene.line_of(f"stages[{index}].trim"), (f"{exc} (cell {cell:.3g} m, wall_margin "
                                                                    f"{margin:.3g} m)"))]) from None
    remove = h["x"][:, 2] > height
    t0 = sim.solver.time
    new = remove_grains(sim, remove)
    runner.replace_simulation(new, group_before=schema.SETTLED)
    g = runner.sim.grains
    info = {"surface_height": height, "removed": int(remove.sum()), "grain_count": g.count,
            "packing_fraction": analysis.bulk_packing_fraction(g.radius, scene.container, height)}
    info["packing_fraction_core"] = analysis.core_packing_fraction(g.position, g.radius, scene.container, height,
                                                                   margin=2 * d_max)  # (NaN for a thin bed)
    runner.results.update({k: info[k] for k in ("surface_height", "packing_fraction", "packing_fraction_core")})
    runner.writer.results(runner.results)
    log.info("trim: surface at %.5g m, %d grains removed, %d left, packing fraction %.4f", height, info["removed"],
             g.count, info["packing_fraction"])
    return runner.record(f"{index:02d}_trim", 0, t0, time.perf_counter() - t_wall, **info)


def stage_relax(runner, stage, index):
    """``relax``: run for ``time`` with the scene's own friction."""
    runner.solver.restore_friction()
    wall = runner.advance(_steps(runner, stage.time) - runner.stage_steps_done(), f"relax[{index}]")
    return runner.record(f"{index:02d}_relax", runner.stage_steps_done(), runner.stage_t_start(), wall)


def _surface_height(runner):
    """z_s: the trim's surface height if a trim ran, else the flat-surface height of the bed now — then the
    bed's bulk and core packing fractions are measured too (a bed seeded from a file reports them as well)."""
    if "surface_height" in runner.results:
        return float(runner.results["surface_height"])
    sim = runner.sim
    d_max = 2 * sim.model.radius_max
    h = sim.state.to_host(("x", "radius"))
    z_s = analysis.flat_surface_height(h["x"], h["radius"], sim.scene.container, 2 * d_max, d_max)
    measures = {"surface_height": z_s,
                "packing_fraction": analysis.bulk_packing_fraction(h["radius"], sim.scene.container, z_s)}
    measures["packing_fraction_core"] = analysis.core_packing_fraction(h["x"], h["radius"], sim.scene.container,
                                                                       z_s, margin=2 * d_max)  # (NaN: a thin bed)
    runner.results.update(measures)
    runner.writer.results(runner.results)
    return z_s


def model_needs(scene) -> StageNeeds:
    """What the stages of ``scene`` add to its model: a settle's friction overrides and the impact's projectile."""
    settles = [st for st in scene.stages if st.kind == "settle"]
    return StageNeeds(friction=tuple(st.friction for st in settles if st.friction is not None),
                      rolling_friction=tuple(st.rolling_friction for st in settles if st.rolling_friction is not None),
                      projectile_materials=tuple(st.projectile.material for st in scene.stages if st.kind == "impact"))


def clear_height(x, radius, r_p, x0, y0) -> float:
    """The centre height [m] of a sphere of radius ``r_p`` [m] above (``x0``, ``y0``) [m] that touches none of the
    grains at ``x`` (N, 3) [m] with ``radius`` (N,) [m]: the lowest clear height plus a gap of 1 % of the smallest
    radius (``r_p`` above z = 0 where no grain lies under it)."""
    rho = np.hypot(x[:, 0] - x0, x[:, 1] - y0)
    under = rho < r_p + radius
    z_c = float(np.max(x[under, 2] + np.sqrt((r_p + radius[under]) ** 2 - rho[under] ** 2))) if under.any() else r_p
    return z_c + 0.01 * float(np.min(radius))


def place_projectile(runner, spec):
    """A :class:`demwarp.core.projectile.Projectiles` of one sphere above the impact point ``spec.position`` (the axis by
    default), just clear of every grain, moving down at V_p = sqrt(2 g h) with the asked spin
    (|ω| = (V_p/D_p) sqrt(10 K_ω/K_v), docs/physics.md §12.1)."""
    from ..core.projectile import Projectiles

    sim = runner.sim
    scene = sim.scene
    r_p = 0.5 * spec.diameter
    h = sim.state.to_host(("x", "radius"))
    x0, y0 = spec.position
    z_c = clear_height(h["x"], h["radius"], r_p, x0, y0)
    g = float(np.linalg.norm(sim.model.gravity))
    v_p, omega = analysis.impact_velocity(spec, g)
    names = sim.model.material_names
    m = names.index(spec.material)
    down = np.asarray(sim.model.gravity) / g if g > 0 else np.array([0.0, 0.0, -1.0])
    return Projectiles([[x0, y0, z_c]], [v_p * down], [omega], [r_p], [m], [scene.materials[spec.material].density],
                       len(sim.model.walls), sim.state.scalar, sim.device,
                       compensated=sim.state.compensated), v_p, omega


def stage_impact(runner, stage, index):
    """``impact``: the projectile starts just above the surface with the speed of a fall from h; the stage
    ends after ``duration`` or once the projectile, having touched, stayed slower than ``rest_speed`` for
    ``rest_time``. Records the results of docs/physics.md §12 (docs/design.md §7 ``/results``)."""
    sim, solver = runner.sim, runner.solver
    spec = stage.projectile
    z_s = _surface_height(runner)
    if solver.projectiles.count == 0:  # (a resumed impact has its projectile back already)
        proj, v_p, omega = place_projectile(runner, spec)
        solver.add_projectiles(proj, sample_every=sim.scene.output.projectile_every)
        log.info("impact: %.4g m projectile at %.4g m/s, spin %s rad/s, surface at %.5g m", spec.diameter, v_p,
                 np.round(omega, 3).tolist(), z_s)
    dt = sim.model.time_step
    state = {"touched": False, "rest_since": None, "warned": False}
    d_grain = 2 * sim.model.radius_max

    def at_rest(obs):
        last = solver.last_sample()
        if last is None:
            return False
        _step, t, sample = last
        if not state["warned"]:
            gap = float(floor_gap(sim.model.walls, sample[0, 0], 0.5 * spec.diameter)[0])
            if gap < d_grain:
                state["warned"] = True
                log.warning("impact: the projectile came within %.3g mm of the container's floor (less than a grain "
                            "diameter, %.3g mm) at t = %.4g s: the bed is too thin for this impact, and its depth "
                            "and crater feel the floor", 1e3 * gap, 1e3 * d_grain, t)
        if np.linalg.norm(sample[0, 3]) > 0:
            state["touched"] = True
        if not state["touched"]:
            return False
        if np.linalg.norm(sample[0, 1]) < stage.rest_speed:
            state["rest_since"] = t if state["rest_since"] is None else state["rest_since"]
            return t - state["rest_since"] >= stage.rest_time
        state["rest_since"] = None
        return False

    wall = runner.advance(_steps(runner, stage.duration) - runner.stage_steps_done(), f"impact[{index}]",
                          stop=at_rest, check_steps=max(1, int(round(0.2 * stage.rest_time / dt))))
    results = impact_results(runner, spec, z_s, stage.rest_speed)
    runner.results.update(results)
    runner.writer.results(runner.results)
    return runner.record(f"{index:02d}_impact", runner.stage_steps_done(), runner.stage_t_start(), wall, **results)


def impact_results(runner, spec, z_s, rest_speed) -> dict:
    """The crater results from the projectile series of result.h5 and the bed as it is now."""
    sim = runner.sim
    series = runner.writer.projectile_series()
    g = float(np.linalg.norm(sim.model.gravity))
    mass = float(sim.solver.projectiles.mass.numpy()[0])
    out = analysis.projectile_metrics(series["time"], series["position"], series["velocity"], series["force"],
                                      surface_height=z_s, radius=0.5 * spec.diameter, mass=mass, gravity=g,
                                      rest_speed=rest_speed)
    d_max = 2 * sim.model.radius_max
    h = sim.state.to_host(("x", "radius"))
    profile = analysis.bed_crater_profile(h["x"], h["radius"], sim.scene.container, centre=spec.position, d_max=d_max)
    out["crater_diameter"] = analysis.crater_diameter(*profile)
    out["crater_diameter_level"] = analysis.crater_level_diameter(*profile, z_s)
    out["surface_height"] = z_s
    gap = float(np.min(floor_gap(sim.model.walls, series["position"], 0.5 * spec.diameter), initial=np.inf))
    out["floor_gap"] = gap if np.isfinite(gap) else float("nan")
    out["reached_floor"] = float(gap < d_max)
    return out


STAGES = {"run": stage_run, "settle": stage_settle, "trim": stage_trim, "relax": stage_relax,
          "impact": stage_impact, **LAB_STAGES}
