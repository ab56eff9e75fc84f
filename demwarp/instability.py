"""The instability errors of the solver's error word: what went wrong by which step, what was kept, what to change."""

from demwarp.kernels.types import ERROR_NONFINITE, ERROR_OVERLAP, ERROR_SPEED

from .errors import InstabilityError


def instability(err, model, bad_step: int, kept: str, capacity: int) -> InstabilityError:
    """The error of an error word's raised bits: what went wrong by which step, what was kept, what to change."""
    if err[ERROR_NONFINITE]:
        return InstabilityError(
            f"non-finite position or velocity by step {bad_step}: the integration blew up; {kept}; "
            f"reduce time_step (now {model.time_step:.3g} s, Rayleigh time {model.rayleigh_time:.3g} s)")
    if err[ERROR_OVERLAP]:
        return InstabilityError(
            f"an overlap above solver.max_overlap_ratio = {model.max_overlap_ratio:g} of a grain radius by step "
            f"{bad_step}; {kept}; reduce time_step (now {model.time_step:.3g} s) or check for overlapping initial "
            f"grains")
    if err[ERROR_SPEED]:
        return InstabilityError(
            f"a grain or projectile moved faster than solver.max_speed = {model.max_speed:g} m/s by step {bad_step} "
            f"(an explosion); {kept}; reduce time_step (now {model.time_step:.3g} s) or raise solver.max_speed if "
            f"such speeds are real")
    return InstabilityError(
        f"a neighbour row outgrew its {capacity} slots by step {bad_step} and no restore point was kept to step "
        f"again from; {kept}; run with keep_last_good on")
