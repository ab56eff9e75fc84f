"""The granular lab's stages (docs/design.md §2): a wall moved or removed, glued grains, a pour, a heap measured.

Together with ``settle`` they make the standard protocols: a lifted-cylinder heap (settle in a cylinder, ``glue`` the
base layer, ``move_wall`` the cylinder up, settle on the translational energy, ``heap``), a column collapse
(``move_wall`` with ``remove``), a plate pushed into a bed. Each returns a
:class:`demwarp.pipeline.runner.StageRecord`, as the stages of :mod:`demwarp.pipeline.stages`.
"""

from __future__ import annotations

import logging
import time

import numpy as np

from .. import analysis
from ..errors import ConfigError

log = logging.getLogger(__name__)

#: what the heap stage writes to /results (NaN where the heap could not be measured)
HEAP_RESULTS = ("angle_of_repose", "angle_of_repose_sd", "angle_height_ratio", "heap_height", "heap_radius")


def stage_move_wall(runner, stage, index):
    """``move_wall``: the wall moves at ``stage.velocity`` for ``stage.time`` (whole steps) with the grains, then
    stops where it is, or is removed (``remove``; with no velocity, at once); a grain frame as it starts."""
    solver = runner.solver
    steps = int(round(stage.time / runner.sim.model.time_step))
    wall = 0.0
    if steps > 0:
        if runner.stage_steps_done() == 0:  # (a resumed stage has its wall moving already: the checkpoint's)
            runner.frame()  # (the bed as the wall starts: a twin run elsewhere starts from it)
            solver.move_wall(stage.wall, stage.velocity)
            log.info("move_wall: %s at %s m/s for %g s", stage.wall, list(stage.velocity), stage.time)
        wall = runner.advance(steps - runner.stage_steps_done(), f"move_wall[{index}]")
    solver.move_wall(stage.wall, (0.0, 0.0, 0.0))
    if stage.remove:
        solver.move_wall(stage.wall, None)
        log.info("move_wall: %s removed at t = %.4g s", stage.wall, solver.time)
    moved = [v * steps * runner.sim.model.time_step for v in stage.velocity]
    return runner.record(f"{index:02d}_move_wall", runner.stage_steps_done(), runner.stage_t_start(), wall,
                         wall_name=stage.wall, displacement=np.asarray(moved), removed=bool(stage.remove))


def _marked(sim, index):
    """The grains the grains file marks ((N,) bool, stable-id order); ConfigError if it marks none or has no
    glued column."""
    where = sim.scene.line_of(f"stages[{index}].glue.marked")
    if sim.grains.marked is None:
        raise ConfigError([(where, "the grains have no glued column (a grains file with a column 'glued' marks them)")])
    selected = np.asarray(sim.grains.marked, dtype=bool)
    if not selected.any():
        raise ConfigError([(where, "the grains file marks no grain")])
    return selected


def _by_height(sim, stage, index):
    """The grains whose centre is below ``stage.below`` (or above ``stage.above``) ((N,) bool, stable-id order);
    ConfigError if there are none."""
    z = sim.state.to_host(("x",))["x"][:, 2]
    selected = z < stage.below if stage.below is not None else z > stage.above
    if not selected.any():
        key, where = ("below", f"below {stage.below:g} m (the lowest is at {z.min():.4g} m)") if stage.below is not None \
            else ("above", f"above {stage.above:g} m (the highest is at {z.max():.4g} m)")
        raise ConfigError([(sim.scene.line_of(f"stages[{index}].glue.{key}"), f"no grain has its centre {where}")])
    return selected


def stage_glue(runner, stage, index):
    """``glue``: the grains whose centre is below ``stage.below`` (or above ``stage.above``, or those the grains file
    marks) are fixed where they are (a rough base, a hopper's held grains); a grain frame of the bed so glued is
    written."""
    t_wall = time.perf_counter()
    sim = runner.sim
    selected = _marked(sim, index) if stage.marked else _by_height(sim, stage, index)
    count = runner.solver.glue(selected)
    runner.frame()  # (the bed with its base, as a twin run elsewhere starts from it)
    log.info("glue: %d grains fixed (%d left free)", count, len(selected) - count)
    runner.results["glued_grains"] = float(count)
    runner.writer.results(runner.results)
    return runner.record(f"{index:02d}_glue", 0, runner.solver.time, time.perf_counter() - t_wall, glued=count)


def stage_pour(runner, stage, index):
    """``pour``: the glued grains above ``stage.above`` fall in turn, the lowest first, ``stage.rate`` per second at
    ``stage.velocity``, every millisecond a batch, while the grains run for ``stage.time``."""
    from ..core.state import mass_properties

    sim, solver = runner.sim, runner.solver
    dt = sim.model.time_step
    total = int(round(stage.time / dt))
    batch = max(1, int(round(1e-3 / dt)))  # steps between releases
    names = sim.model.material_names
    mass, inertia = mass_properties(sim.grains.radius, sim.grains.material,
                                    [sim.scene.materials[n].density for n in names])
    released = 0
    wall = 0.0
    while runner.stage_steps_done() < total:
        done = runner.stage_steps_done()
        if done % batch:  # (resumed within a batch: its release was done; on to the next)
            wall += runner.advance(min(batch - done % batch, total - done), f"pour[{index}]")
            continue
        h = sim.state.to_host(("x", "inv_mass"))
        held = (h["inv_mass"] == 0) & (h["x"][:, 2] > stage.above)
        k = runner.stage_steps_done() // batch  # (the batch's quota from its number alone: a resume takes the same)
        quota = int(round(stage.rate * (k + 1) * batch * dt)) - int(round(stage.rate * k * batch * dt))
        take = min(quota, int(held.sum()))
        if take:
            order = np.flatnonzero(held)[np.argsort(h["x"][held, 2], kind="stable")[:take]]
            go = np.zeros(len(held), dtype=bool)
            go[order] = True
            solver.release(go, mass, inertia, stage.velocity)
            released += take
        wall += runner.advance(min(batch, total - runner.stage_steps_done()), f"pour[{index}]")
    left = int(np.count_nonzero(sim.state.to_host(("inv_mass",))["inv_mass"] == 0))
    log.info("pour: %d grains released in %g s (%d still glued)", released, stage.time, left)
    return runner.record(f"{index:02d}_pour", runner.stage_steps_done(), runner.stage_t_start(), wall,
                         released=released, glued_left=left)


def stage_heap(runner, stage, index):
    """``heap``: the angle of repose of the heap as it lies now (:func:`demwarp.analysis.angle_of_repose`, on the
    floor: every grain counts, the walls' footprint aside) into ``/results``: ``angle_of_repose`` [°] with its
    spread over the sectors, ``angle_height_ratio`` [°], ``heap_height`` and ``heap_radius`` [m]."""
    from ..config.scene import Container

    t_wall = time.perf_counter()
    sim = runner.sim
    h = sim.state.to_host(("x", "radius"))
    cell = stage.cell if stage.cell is not None else 2 * sim.model.radius_max
    try:
        out = analysis.angle_of_repose(h["x"], h["radius"], Container(shape="floor", material="-"), cell=cell,
                                       sectors=stage.sectors, low=stage.low, high=stage.high)
    except ValueError as exc:  # (no heap to fit is a result, not bad input: NaN, and the cause said)
        log.warning("heap: no angle of repose measured: %s", exc)
        out = dict.fromkeys(HEAP_RESULTS, float("nan"))
    runner.results.update(out)
    runner.writer.results(runner.results)
    log.info("heap: angle of repose %.2f ± %.2f° (flank fit, %d sectors), atan(H/R) %.2f°, H %.4g m, R %.4g m",
             out["angle_of_repose"], out["angle_of_repose_sd"], stage.sectors, out["angle_height_ratio"],
             out["heap_height"], out["heap_radius"])
    return runner.record(f"{index:02d}_heap", 0, sim.solver.time, time.perf_counter() - t_wall, **out)


LAB_STAGES = {"move_wall": stage_move_wall, "glue": stage_glue, "pour": stage_pour, "heap": stage_heap}
