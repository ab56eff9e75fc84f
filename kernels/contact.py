"""Hertz-Mindlin contact law with tangential history and rolling resistance (docs/physics.md §2-4).

One ``@wp.func`` evaluates one contact seen from grain *i*; grain-grain pairs and grain-wall
contacts share it (a wall is a partner of infinite radius and mass, docs/physics.md §1.3, §5).

The law is built by :func:`make_contact_law` for one scalar type and one set of compile-time
switches (rolling model, friction on/off), so that a scene compiles only the code it uses
(docs/design.md §4). Runtime switches (``limit_force``, ``tangential_damping``, ``friction_cap``, history
update) are plain integer arguments: they cost one branch, not a kernel variant.
"""

import warp as wp

from .types import ContactSwitches, Namespace, make_types

# Rolling-resistance models (docs/physics.md §4); mirrored by demwarp.core.model.RollingModel.
ROLLING_NONE = wp.constant(0)
ROLLING_EPSD2 = wp.constant(1)
ROLLING_CDT = wp.constant(2)

_laws = {}
_spring_contacts = {}


def make_contact_law(scalar, rolling_model: int, friction: bool):
    """Return the contact-law ``wp.func`` for one scalar type and one set of switches.

    Args:
        scalar: ``wp.float32`` or ``wp.float64``.
        rolling_model: ``ROLLING_NONE``, ``ROLLING_EPSD2`` or ``ROLLING_CDT``.
        friction: False compiles no tangential force, spring or torque (every μ is 0).
    """
    key = (scalar, int(rolling_model), bool(friction))
    if key in _laws:
        return _laws[key]
    vec3 = wp.types.vector(3, scalar)
    rolling = int(rolling_model)
    # 2*sqrt(5/6): the damping prefactor of LIGGGHTS' Hertz model (docs/physics.md §2.1)
    # (a closure float keeps full precision in float64; an expression inside scalar() would not)
    damp_c = scalar(1.8257418583505538)
    four_thirds = 4.0 / 3.0

    @wp.func
    def normal_force(n: vec3, delta: scalar, r_eff: scalar, m_eff: scalar, e_eff: scalar, beta: scalar, v_rel: vec3,
                     sw: ContactSwitches):
        """Hertz's normal force F_n [N] with its dashpot (docs/physics.md §2.1; clamped at 0 with ``limit_force``,
        §2.2), and what the other parts reuse: k_n [N/m], sqrt(R* δ) [m] and v_n = (v_i − v_j)·n [m/s]."""
        sqrt_rd = wp.sqrt(r_eff * delta)
        k_n = scalar(four_thirds) * e_eff * sqrt_rd
        s_n = scalar(2.0) * e_eff * sqrt_rd  # tangent stiffness, not k_n
        gamma_n = -damp_c * beta * wp.sqrt(s_n * m_eff)
        v_n = wp.dot(v_rel, n)  # negative on approach
        f_n = k_n * delta - gamma_n * v_n
        if sw.limit_force != 0:
            f_n = wp.max(f_n, scalar(0.0))
        return f_n, k_n, sqrt_rd, v_n

    @wp.func
    def tangential_force(n: vec3, v_rel: vec3, v_n: scalar, w_lever: vec3, k_t: scalar, m_eff: scalar, beta: scalar,
                         f_cap: scalar, spring_t: vec3, dt: scalar, sw: ContactSwitches):
        """Mindlin's tangential force F_t [N] from the spring ξ (``spring_t`` [m]) and its new value (ξ unchanged in
        the setup call): the spring grows by the tangential relative velocity, is projected onto the contact plane,
        and follows the Coulomb cap ``f_cap`` = μ|F_n| when sliding; the sticking dashpot with ``tangential_damping``,
        capped too with ``cap_total`` (docs/physics.md §3.2-3.3, §10.3, §11)."""
        v_t = v_rel - v_n * n
        v_rel_t = v_t - wp.cross(w_lever, n)
        xi = spring_t
        if sw.update_history != 0:
            xi = xi + v_rel_t * dt
            xi = xi - wp.dot(xi, n) * n  # projection only: the length is not restored (§3.3)
        f_t = -k_t * xi
        f_t_len = wp.length(f_t)
        if f_t_len > f_cap:
            # sliding: Coulomb on the spring alone, no dashpot; the spring follows the cap
            if f_t_len > scalar(0.0):
                f_t = f_t * (f_cap / f_t_len)
            else:
                f_t = vec3(scalar(0.0))
            xi = -f_t / k_t
        else:
            if sw.tangential_damping != 0:
                gamma_t = -damp_c * beta * wp.sqrt(k_t * m_eff)
                f_t = f_t - gamma_t * v_rel_t  # sticking dashpot, uncapped in LIGGGHTS (§10.3)
                if sw.cap_total != 0:
                    f_t_len2 = wp.length(f_t)
                    if f_t_len2 > f_cap:
                        f_t = f_t * (f_cap / f_t_len2)
        new_spring_t = spring_t
        if sw.update_history != 0:
            new_spring_t = xi
        return f_t, new_spring_t

    @wp.func
    def epsd2_torque(n: vec3, w_rel: vec3, k_t: scalar, r_eff: scalar, m_max: scalar, spring_r: vec3, dt: scalar,
                     sw: ContactSwitches):
        """EPSD2's rolling torque M [N m] and its new history (unchanged in the setup call): an elastic-plastic spring,
        k_r = k_t R*², |M| ≤ ``m_max`` = μ_r R*|F_n|, no dashpot (docs/physics.md §4.1), on the tangential part of
        ω_rel (LIGGGHTS), or on all of it with ``resist_torsion`` (twisting resisted by the same spring and cap)."""
        w_rel_t = w_rel
        if sw.resist_torsion == 0:  # (LIGGGHTS 3.8: torsion unresisted, the normal part removed)
            w_rel_t = w_rel - wp.dot(w_rel, n) * n
        m_roll = spring_r
        if sw.update_history != 0:
            m_roll = m_roll + (k_t * r_eff * r_eff * dt) * w_rel_t
        m_len = wp.length(m_roll)
        if m_len > m_max:
            m_roll = m_roll * (m_max / m_len)
        new_spring_r = spring_r
        if sw.update_history != 0:
            new_spring_r = m_roll
        return m_roll, new_spring_r

    @wp.func
    def cdt_torque(n: vec3, w_rel: vec3, mu_r: scalar, k_n: scalar, delta: scalar, r_eff: scalar):
        """CDT's rolling torque [N m]: constant, along ω_rel, from the elastic normal force k_n δ (docs/physics.md
        §4.2); zero without relative rotation."""
        m_roll = vec3(scalar(0.0))
        w_len = wp.length(w_rel)
        if w_len > scalar(0.0):
            m_roll = (mu_r * k_n * delta * r_eff / w_len) * w_rel
            m_roll = m_roll - wp.dot(m_roll, n) * n  # torsion removed after scaling
        return m_roll

    @wp.func
    def contact_law(
        n: vec3,
        delta: scalar,
        r_eff: scalar,
        m_eff: scalar,
        e_eff: scalar,
        g_eff: scalar,
        beta: scalar,
        mu: scalar,
        mu_r: scalar,
        v_rel: vec3,
        w_lever: vec3,
        w_rel: vec3,
        lever_i: scalar,
        spring_t: vec3,
        spring_r: vec3,
        dt: scalar,
        sw: ContactSwitches,
    ):
        """Hertz-Mindlin force and torque on grain i from one contact (docs/physics.md §2.1, §3, §4).

        Args (SI):
            n: unit normal pointing from the partner (or the wall) to grain i.
            delta: overlap δ > 0 [m].
            r_eff, m_eff: R* [m] and m* [kg] (§1.3; walls: R_i, m_i).
            e_eff, g_eff, beta: E* [Pa], G* [Pa], β = ln e/sqrt(ln²e + π²) of the material pair (§1.2).
            mu, mu_r: sliding and rolling friction of the pair.
            v_rel: v_i - v_j [m/s] (half-step velocities, §6.1).
            w_lever: cr_i ω_i + cr_j ω_j [m/s], lever arms cr = R - δ/2 (walls: cr_i ω_i) (§3.1).
            w_rel: relative angular velocity of the rolling models [rad/s] (§4.0).
            lever_i: cr_i = R_i - δ/2 [m], lever arm of the torque on i (§3.4).
            spring_t: tangential spring ξ [m], grain i's view (§3.3).
            spring_r: EPSD2 rolling torque history M_hist [N m], grain i's view (§4.1).
            dt: time step [s]; sw: the runtime switches (:class:`ContactSwitches`): update_history 0 in the setup
            call (§6.1), limit_force clamps F_n ≥ 0 (§2.2), tangential_damping puts γ_t on (§3.2), cap_total caps
            |F_t| ≤ μ|F_n| after the dashpot (`friction_cap: total`, §11).

        Returns:
            (force on i [N], torque on i [N m], new ξ, new M_hist, F_n [N]).
        """
        f_n, k_n, sqrt_rd, v_n = normal_force(n, delta, r_eff, m_eff, e_eff, beta, v_rel, sw)
        force = f_n * n
        torque = vec3(scalar(0.0))
        new_spring_t = spring_t
        new_spring_r = spring_r
        abs_f_n = wp.abs(f_n)
        k_t = scalar(8.0) * g_eff * sqrt_rd
        if wp.static(friction):
            f_t, new_spring_t = tangential_force(n, v_rel, v_n, w_lever, k_t, m_eff, beta, mu * abs_f_n, spring_t, dt,
                                                 sw)
            force = force + f_t
            torque = -lever_i * wp.cross(n, f_t)
        if wp.static(rolling == 1):
            m_roll, new_spring_r = epsd2_torque(n, w_rel, k_t, r_eff, mu_r * r_eff * abs_f_n, spring_r, dt, sw)
            torque = torque - m_roll
        if wp.static(rolling == 2):
            torque = torque - cdt_torque(n, w_rel, mu_r, k_n, delta, r_eff)
        return force, torque, new_spring_t, new_spring_r, f_n

    _laws[key] = contact_law
    return contact_law


def make_spring_contact(scalar, rolling_model: int, friction: bool):
    """Return the namespace of ``touch`` and ``release``: one contact with its history, the one law every contact of a
    grain runs (grain-grain, grain-wall, grain-projectile, projectile-wall; docs/physics.md §2-5, §7.2).

    ``touch(n, delta, r_eff, m_eff, p, tables, v_rel, w_lever, w_rel, lever_i, springs, s, dt, sw)`` evaluates
    :func:`make_contact_law`'s law for pair-table entry ``p`` with the springs of slot ``s`` and writes them back
    (unless it is the setup call); it returns the force [N] and torque [N m] on the owner of the slot.
    ``release(springs, s, sw, keep)`` is a slot whose contact is apart: its springs are zeroed, unless ``keep`` (a
    grain pair under ``pair_history: keep_until_rebuild``, kept until the next rebuild) or the setup call.
    """
    key = (scalar, int(rolling_model), bool(friction))
    if key in _spring_contacts:
        return _spring_contacts[key]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)
    law = make_contact_law(scalar, rolling_model, friction)

    @wp.func
    def touch(n: vec3, delta: scalar, r_eff: scalar, m_eff: scalar, p: int, tables: types.PairTables, v_rel: vec3,
              w_lever: vec3, w_rel: vec3, lever_i: scalar, springs: types.Springs, s: int, dt: scalar,
              sw: ContactSwitches):
        """Force [N] and torque [N m] of a touching contact on the owner of slot ``s``; its springs updated."""
        fc, tc, st, sr, _fn = law(
            n, delta, r_eff, m_eff, tables.e[p], tables.g[p], tables.beta[p], tables.mu[p], tables.mu_r[p], v_rel,
            w_lever, w_rel, lever_i, springs.t[s], springs.r[s], dt, sw,
        )
        if sw.update_history != 0:
            springs.t[s] = st
            springs.r[s] = sr
        return fc, tc

    @wp.func
    def release(springs: types.Springs, s: int, sw: ContactSwitches, keep: int):
        """Slot ``s`` is apart: its springs are zeroed unless ``keep`` or the setup call."""
        if sw.update_history != 0 and keep == 0:
            springs.t[s] = vec3(scalar(0.0))
            springs.r[s] = vec3(scalar(0.0))

    _spring_contacts[key] = Namespace(touch=touch, release=release)
    return _spring_contacts[key]
