"""The stages of a scene (DESIGN §2): each a function of the runner, which owns model, state and solver.

Stages ask the runner to advance and read the state; they never launch a kernel. Each returns a
:class:`demwarp.runner.StageRecord` (written to ``/stages/<nn>_<kind>``).
"""

from __future__ import annotations

import logging

import numpy as np

from . import analysis
from .errors import ConfigError
from .simulation import remove_grains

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

    def settled(obs):
        reached["value"] = obs.kinetic_energy / n < stage.kinetic_energy_per_grain
        return reached["value"]

    try:
        wall = runner.advance(_steps(runner, stage.max_time) - runner.stage_steps_done(), f"settle[{index}]",
                              stop=settled, check_steps=_steps(runner, stage.check_every))
    finally:
        solver.restore_friction()
    obs = solver.observables()
    if not reached["value"]:
        log.warning("settle: kinetic energy per grain %.3g J is still above %.3g J after max_time = %g s",
                    obs.kinetic_energy / n, stage.kinetic_energy_per_grain, stage.max_time)
    info = {"kinetic_energy_per_grain": obs.kinetic_energy / n, "settled": bool(reached["value"])}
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
    """``trim``: delete every grain whose centre is above the flat-surface height (physics.md §12.3 reading:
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
        raise ConfigError([(scene.line_of(f"stages[{index}].trim"), f"{exc} (cell {cell:.3g} m, wall_margin "
                                                                    f"{margin:.3g} m)")]) from None
    remove = h["x"][:, 2] > height
    t0 = sim.solver.time
    new = remove_grains(sim, remove)
    runner.replace_simulation(new, group_before="settled")
    g = runner.sim.grains
    info = {"surface_height": height, "removed": int(remove.sum()), "grain_count": g.count,
            "packing_fraction": analysis.bulk_packing_fraction(g.radius, scene.container, height)}
    try:
        info["packing_fraction_core"] = analysis.core_packing_fraction(g.position, g.radius, scene.container, height,
                                                                       margin=2 * d_max)
    except ValueError:
        pass
    log.info("trim: surface at %.5g m, %d grains removed, %d left, packing fraction %.4f", height, info["removed"],
             g.count, info["packing_fraction"])
    return runner.record(f"{index:02d}_trim", 0, t0, time.perf_counter() - t_wall, **info)


def stage_relax(runner, stage, index):
    """``relax``: run for ``time`` with the scene's own friction."""
    runner.solver.restore_friction()
    wall = runner.advance(_steps(runner, stage.time) - runner.stage_steps_done(), f"relax[{index}]")
    return runner.record(f"{index:02d}_relax", runner.stage_steps_done(), runner.stage_t_start(), wall)


STAGES = {"run": stage_run, "settle": stage_settle, "trim": stage_trim, "relax": stage_relax}
