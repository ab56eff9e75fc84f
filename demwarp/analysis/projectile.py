"""The projectile's impact measures from its sampled trajectory: depth, rebound, the stopping times, the
deceleration, the spin (docs/physics.md §12)."""

from __future__ import annotations

import math

import numpy as np

#: the share of the impact speed below which a projectile counts as stopped for :func:`final_stop_time`
STOP_FRACTION = 0.01


def final_stop_time(time, velocity, fraction=STOP_FRACTION) -> float:
    """The instant [s] the projectile's vertical velocity reaches zero for good (the study's end of the impact).

    ``time`` (S,) and ``velocity`` (S, 3) start at the first contact, with the impact speed V_p = |v| there. The
    projectile is stopping once its speed stays below ``fraction`` V_p to the end; the instant is the first zero
    of V_z from the last sample at or above ``fraction`` V_p on (the sign change, linearly interpolated between
    samples), or, when V_z does not change sign after it, the first sample of the stop. Jitter at rest, below
    ``fraction`` V_p, can at most bring the instant forward to its own first zero. NaN when the speed does not
    stay below ``fraction`` V_p (the projectile did not stop).
    """
    time = np.asarray(time, dtype=float)
    v = np.asarray(velocity, dtype=float)
    if time.size == 0:
        return float("nan")
    speed = np.linalg.norm(v, axis=1)
    fast = np.nonzero(speed >= fraction * speed[0])[0]
    if fast.size == 0:
        return float(time[0])
    last = int(fast[-1])  # the last sample at or above fraction V_p
    if last + 1 >= time.size:
        return float("nan")
    vz = v[last:, 2]
    change = np.nonzero(np.sign(vz[1:]) != np.sign(vz[:-1]))[0]
    if change.size == 0:
        return float(time[last + 1])
    j = last + int(change[0])
    a, b = v[j, 2], v[j + 1, 2]
    w = a / (a - b) if a != b else 0.0
    return float(time[j] + w * (time[j + 1] - time[j]))


def projectile_metrics(time, position, velocity, contact_force, *, surface_height, radius, mass, gravity,
                       rest_speed) -> dict:
    """The projectile's impact measures of docs/physics.md §12.1 from its sampled trajectory.

    Args:
        time: [s], (S,); position, velocity, contact_force: (S, 3) [m], [m/s], [N] (grains' force on it,
            gravity excluded); surface_height z_s [m]; radius [m]; mass [kg]; gravity g > 0 [m/s²];
            rest_speed [m/s]: below it the projectile counts as at rest.

    Returns a dict (SI): ``t_contact`` (t = 0 of the study: the first sample with a grain force),
    ``penetration_depth`` δ = max y with y = z_s − (z_c − R) (positive downward), ``final_depth`` (y at
    the end), ``rebound`` = z_c(end) − min z_c ≥ 0, ``first_stop_time`` (first V_z ≥ 0 after contact,
    when δ is reached), ``final_stop_time`` (the study's t_c, the instant V_z reaches zero for good: see
    :func:`final_stop_time`; NaN if the projectile does not stop), ``stopping_time`` (from contact until the speed
    stays below ``rest_speed``; NaN if it never does), ``peak_deceleration`` max a_y with a_y = F_c,z/m − g
    (positive upward). The times are from the first contact.
    """
    time = np.asarray(time, dtype=float)
    z = np.asarray(position, dtype=float)[:, 2]
    v = np.asarray(velocity, dtype=float)
    fz = np.asarray(contact_force, dtype=float)[:, 2]
    touching = np.nonzero(np.linalg.norm(np.asarray(contact_force, dtype=float), axis=1) > 0)[0]
    nan = float("nan")
    if touching.size == 0:
        return {"t_contact": nan, "penetration_depth": nan, "final_depth": nan, "rebound": nan,
                "first_stop_time": nan, "final_stop_time": nan, "stopping_time": nan, "peak_deceleration": nan}
    k0 = int(touching[0])
    t0 = time[k0]
    y = surface_height - (z - radius)
    after = slice(k0, None)
    up = np.nonzero(v[k0:, 2] >= 0)[0]
    speed = np.linalg.norm(v, axis=1)
    moving = np.nonzero(speed[k0:] >= rest_speed)[0]
    if moving.size == 0:
        t_rest = t0
    elif k0 + moving[-1] + 1 < len(time):
        t_rest = time[k0 + moving[-1] + 1]
    else:
        t_rest = nan
    return {
        "t_contact": float(t0),
        "final_stop_time": final_stop_time(time[k0:], v[k0:]) - float(t0),
        "penetration_depth": float(np.max(y[after])),
        "final_depth": float(y[-1]),
        "rebound": float(z[-1] - np.min(z[after])),
        "first_stop_time": float(time[k0 + up[0]] - t0) if up.size else nan,
        "stopping_time": float(t_rest - t0),
        "peak_deceleration": float(np.max(fz[after] / mass - gravity)),
    }


def spin_for_ratio(ratio, v_p, d_p) -> float:
    """|ω| [rad/s] giving K_ω/K_v = ``ratio`` for a solid sphere: |ω| = (V_p/D_p)·sqrt(10 ratio) (§12.1)."""
    return v_p / d_p * math.sqrt(10 * ratio)


def impact_velocity(spec, gravity) -> tuple:
    """(V_p [m/s], ω (3,) [rad/s]) of a projectile spec (an impact stage's ``projectile``: ``drop_height`` [m],
    ``diameter`` [m], and ``spin`` [rad/s] or ``spin_ratio`` K_ω/K_v about ``spin_axis``) under ``gravity`` g > 0
    [m/s²]: V_p = sqrt(2 g h), |ω| = (V_p/D_p)·sqrt(10 K_ω/K_v) (§12.1)."""
    v_p = math.sqrt(2.0 * gravity * spec.drop_height)
    if spec.spin_ratio is not None:
        omega = spin_for_ratio(spec.spin_ratio, v_p, spec.diameter) * np.asarray(spec.spin_axis, dtype=float)
    else:
        omega = np.asarray(spec.spin, dtype=float)
    return v_p, omega


def spin_ratio(omega, v_p, d_p) -> float:
    """K_ω/K_v = D_p²|ω|²/(10 V_p²) of a solid sphere (§12.1)."""
    return d_p**2 * float(np.dot(omega, omega)) / (10 * v_p**2)


def revolution_angle(time, angular_velocity, axis) -> float:
    """α = ∫ ω·ŝ dt in degrees (trapezoidal), ŝ the unit spin axis (§12.1; the study's α_y is about our z)."""
    s = np.asarray(axis, dtype=float)
    s = s / np.linalg.norm(s)
    w = np.asarray(angular_velocity, dtype=float) @ s
    t = np.asarray(time, dtype=float)
    return float(np.degrees(np.sum(0.5 * (w[1:] + w[:-1]) * np.diff(t))))


def vertical_deceleration(contact_force_z, mass, gravity) -> np.ndarray:
    """a_y(t) = F_c,z/m_p − g [m/s²], positive upward (docs/physics.md §12.1; the study's Eq. 2 with F_p/m_p)."""
    return np.asarray(contact_force_z, dtype=float) / mass - gravity


def inertial_deceleration(a_y, penetration, kappa, mass, gravity) -> np.ndarray:
    """a_y,inertial = a_y + g − (κ/m_p) y (the study's Eq. 13): the part of the drag left after the
    depth-proportional friction κ y; the Katsuragi–Durian model makes it V²/d_1."""
    return np.asarray(a_y, dtype=float) + gravity - kappa / mass * np.asarray(penetration, dtype=float)
