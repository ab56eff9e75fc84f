"""The instability errors of the solver's error word: what went wrong by which step, how large it was, what was kept
and what to change. The bad state is measured before the solver goes back to the last good one (:func:`diagnose`),
so that a message can tell a physical overlap (the grains too soft for the impact: a smaller step does not help)
from a step too long for the contacts."""

from __future__ import annotations

import math

import numpy as np

from demwarp.kernels.types import ERROR_NONFINITE, ERROR_OVERLAP, ERROR_SPEED

from ..errors import InstabilityError
from .model import floor_gap

#: an overlap under the projectile counts as pressed against the floor within this many grain diameters of it
FLOOR_CHAIN_DIAMETERS = 3.0


def diagnose(solver) -> dict:
    """Measures of the bad state (host reads): the fastest grain or projectile [m/s] and which, and the softest
    grain pair's Hertz overlap at that speed (δ/R of two equal spheres meeting at it, docs/physics.md §8.2)."""
    st, pj, m = solver.state, solver.projectiles, solver.model
    v = st.v.numpy().astype(np.float64)
    speed = np.linalg.norm(v, axis=1) if len(v) else np.zeros(1)
    k = int(np.nanargmax(np.nan_to_num(speed, nan=np.inf))) if speed.size else 0
    out = {"speed": float(speed[k]) if speed.size else 0.0, "fastest": "a grain"}
    if pj.count:
        vp = np.linalg.norm(pj.v.numpy().astype(np.float64), axis=1)
        if float(vp.max()) > out["speed"]:
            out.update(speed=float(vp.max()), fastest="the projectile")
        out.update(_floor_chain(st, pj, m))
    mats = st.material.numpy()
    radius, mass = st.radius.numpy().astype(np.float64), st.mass.numpy().astype(np.float64)
    e_min = min((m.pair_e[a, a], a) for a in {int(x) for x in mats}) if len(mats) else (math.inf, 0)
    grain = int(np.argmax(mats == e_min[1])) if len(mats) else 0
    v_hit = out["speed"] if math.isfinite(out["speed"]) else 0.0
    if len(mats) and v_hit > 0:
        r_eff, m_eff = 0.5 * radius[grain], 0.5 * mass[grain]
        delta = (15.0 * m_eff * v_hit**2 / (16.0 * e_min[0] * math.sqrt(r_eff))) ** 0.4
        out["hertz_overlap"] = delta / radius[grain]
        out["softest"] = m.material_names[e_min[1]]
    return out


def _worst_grain(x, radius, walls):
    """The grain [index] of the deepest overlap δ/min(R_i, R_j) with another grain or a wall, and that ratio."""
    from .input_checks import pair_overlaps

    worst, ratio = -1, -math.inf
    pairs, over = pair_overlaps(x, radius)
    if len(pairs):
        k = int(np.argmax(over))
        i, j = pairs[k]
        worst, ratio = int(i if radius[i] <= radius[j] else j), float(over[k])
    for w in walls:
        over = (radius - w.distance(x)) / radius
        k = int(np.argmax(over))
        if over[k] > ratio:
            worst, ratio = k, float(over[k])
    return worst, ratio


def _floor_chain(st, pj, m) -> dict:
    """The projectile's gap to the floor [m] and whether the deepest overlap lies in the grains under it, between it
    and the floor (``under_projectile``): a projectile that presses grains against the floor of a thin bed."""
    p = pj.x.numpy().astype(np.float64)
    r_p = pj.radius.numpy().astype(np.float64)
    gap = floor_gap(m.walls, p, r_p)
    if not np.isfinite(gap).any():
        return {}
    k = int(np.nanargmin(gap))
    out = {"floor_gap": float(gap[k]), "grain_diameter": 2.0 * m.radius_max}
    x, radius = st.x.numpy().astype(np.float64), st.radius.numpy().astype(np.float64)
    worst, _ratio = _worst_grain(x, radius, m.walls)
    if worst >= 0:
        rho = float(np.hypot(*(x[worst, :2] - p[k, :2])))
        out["under_projectile"] = bool(rho < r_p[k] + radius[worst] and x[worst, 2] < p[k, 2])
    return out


def instability(err, model, bad_step: int, kept: str, capacity: int, found=None) -> InstabilityError:
    """The error of an error word's raised bits: what went wrong by which step, what was kept, what to change."""
    found = found or {}
    ratio = model.time_step / model.rayleigh_time
    step = f"time_step (now {model.time_step:.3g} s = {ratio:.2g} of the Rayleigh time {model.rayleigh_time:.3g} s)"
    if err[ERROR_NONFINITE]:
        return InstabilityError(f"non-finite position or velocity by step {bad_step}: the integration blew up; "
                                f"{kept}; reduce {step}")
    if err[ERROR_OVERLAP]:
        head = (f"an overlap above solver.max_overlap_ratio = {model.max_overlap_ratio:g} of a grain radius by step "
                f"{bad_step}")
        hertz = found.get("hertz_overlap", 0.0)
        d = found.get("grain_diameter", 0.0)
        if found.get("floor_gap", math.inf) < d or (found.get("under_projectile")
                                                   and found["floor_gap"] < FLOOR_CHAIN_DIAMETERS * d):
            return InstabilityError(
                f"{head}: the projectile reached the container's floor through the grains (its gap to the floor "
                f"{1e3 * found['floor_gap']:.3g} mm, {found['floor_gap'] / d:.2g} grain diameters of "
                f"{1e3 * d:.3g} mm, the deepest overlap in the grains between them) — the bed is too thin for this "
                f"impact; {kept}; make the bed deeper (grains.count) or lower the drop height (a smaller time_step "
                f"does not help)")
        if hertz > model.max_overlap_ratio:
            return InstabilityError(
                f"{head}: a physical overlap, not a numerical one — {found['fastest']} at {found['speed']:.3g} m/s "
                f"presses the softest grains ({found['softest']}) about {hertz:.2g} of their radius deep (Hertz); "
                f"{kept}; raise their youngs_modulus, lower the speed, or raise solver.max_overlap_ratio (at most 1); "
                f"a smaller time_step does not help")
        return InstabilityError(f"{head}; {kept}; reduce {step}, or check for overlapping initial grains")
    if err[ERROR_SPEED]:
        speed = found.get("speed", math.nan)
        return InstabilityError(
            f"{found.get('fastest', 'a grain or the projectile')} reached {speed:.3g} m/s, above solver.max_speed = "
            f"{model.max_speed:g} m/s, by step {bad_step} (an explosion); {kept}; reduce {step}, or raise "
            f"solver.max_speed if such speeds are real")
    return InstabilityError(
        f"a neighbour row outgrew its {capacity} slots by step {bad_step} and no restore point was kept to step "
        f"again from; {kept}; run with keep_last_good on")
