"""The stages of a scene (DESIGN §2): each a function of the runner, which owns model, state and solver.

Stages ask the runner to advance and read the state; they never launch a kernel.
"""

from __future__ import annotations


def stage_run(runner, stage, index):
    """``run``: plain integration for ``stage.time`` seconds (rounded to whole steps) or ``stage.steps``."""
    dt = runner.sim.model.time_step
    steps = stage.steps if stage.steps is not None else max(1, int(round(stage.time / dt)))
    t0 = runner.solver.time
    wall = runner.advance(steps, f"run[{index}]")
    return runner.record(f"{index:02d}_run", steps, t0, wall)


STAGES = {"run": stage_run}
