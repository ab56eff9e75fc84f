"""The granular lab's stages (docs/design.md §2): a wall moved or removed, a glued base, a heap measured.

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


def stage_glue(runner, stage, index):
    """``glue``: the grains whose centre is below ``stage.below`` are fixed where they are (a rough base); a grain frame
    of the bed so based is written."""
    t_wall = time.perf_counter()
    sim = runner.sim
    h = sim.state.to_host(("x",))
    selected = h["x"][:, 2] < stage.below
    if not selected.any():
        lowest = float(h["x"][:, 2].min()) if len(selected) else float("nan")
        raise ConfigError([(sim.scene.line_of(f"stages[{index}].glue.below"),
                            f"no grain has its centre below {stage.below:g} m (the lowest is at {lowest:.4g} m)")])
    count = runner.solver.glue(selected)
    runner.frame()  # (the bed with its base, as a twin run elsewhere starts from it)
    log.info("glue: %d grains below %.4g m fixed (%d left free)", count, stage.below, len(selected) - count)
    runner.results["glued_grains"] = float(count)
    runner.writer.results(runner.results)
    return runner.record(f"{index:02d}_glue", 0, runner.solver.time, time.perf_counter() - t_wall,
                         glued=count, below=stage.below)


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


LAB_STAGES = {"move_wall": stage_move_wall, "glue": stage_glue, "heap": stage_heap}
