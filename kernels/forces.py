"""Force and torque on every grain: grain-grain contacts, walls and gravity (docs/physics.md §2-6).

Two variants of the pair loop (``solver.pair_list``):

- gather (full list: each pair appears in both rows): one thread per grain walks its own row and
  sums the force on itself, so no atomics are needed and the sum runs in the order of the partners'
  stable ids (the neighbour rows are sorted by id). The result is the same bit for bit after a
  neighbour rebuild or a reordering of the grains. Each row owns its view of the pair's springs; the
  two views stay opposite (docs/physics.md §7.2) because every operation on them is antisymmetric in i and j.
- scatter (half list: each pair in one row only, as LIGGGHTS' list; see demwarp.kernels.grid): each pair is
  evaluated once and its reaction added to the partner with atomics, half the work of a full list; the
  partner's sum then runs in memory order (reordering the grains changes its last bits). The force
  arrays must be zero before the launch.

Order of the sum as LIGGGHTS (docs/physics.md §6.2): pair forces, then walls (`post_force`), then the
projectiles' contacts, then gravity. A projectile (10-25 grain diameters) is not in the grains' cell
grid: each grain's row lists it when within reach (see demwarp.kernels.cells), and the reaction is summed on the
projectile with atomics (deterministic on the CPU, order-dependent in the last bits on CUDA).
"""

import warp as wp

from .contact import make_contact_law
from .types import ERROR_OVERLAP, ContactSwitches, make_types
from .walls import make_wall_geometry

_kernels = {}
_wall_sums = {}

# Registers per thread the CUDA compiler may give the grain force kernel: 3 blocks of 256 threads per SM in float32
# (80), 2 in float64 (128). Unbounded, the kernel with walls and projectiles takes 92 (float32) and 156 (float64), so
# only 2 blocks (1 in float64) fit beside each other; the few values it spills to L1 cost less than the latency the
# missing warps would hide (H100, 10^6 grains: 0.585 -> 0.495 ms per launch; NOTES §14). No effect on the CPU.
FORCE_KERNEL_REGISTERS = {wp.float32: 80, wp.float64: 128}

def make_wall_sum(scalar, rolling_model: int, friction: bool, compensated: bool = False):
    """Return the ``wp.func`` pair (``wall_contact``, ``wall_sum``): one wall's contact with a sphere, and every wall's
    on a sphere (a projectile); ``compensated``: the sphere's centre is x + x_lo (the mixed precision's residual
    ``lo_i`` enters the distances), else ``lo_i`` is not read."""
    key = (scalar, int(rolling_model), bool(friction), bool(compensated))
    if key in _wall_sums:
        return _wall_sums[key]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)
    law = make_contact_law(scalar, rolling_model, friction)
    wall_distance = make_wall_geometry(scalar, compensated)

    @wp.func
    def wall_contact(
        k: int,
        s: int,
        xi: vec3,
        lo_i: vec3,
        vi: vec3,
        wi: vec3,
        ri: scalar,
        mi: scalar,
        mat_i: int,
        walls: types.Walls,
        tables: types.PairTables,
        dt: scalar,
        sw: ContactSwitches,
        spring_t: wp.array(dtype=vec3),
        spring_r: wp.array(dtype=vec3),
    ):
        """Whether wall k touches sphere i (1 or 0), its force [N] and torque [N m] on the sphere, and δ/R_i; the
        contact's springs are slot ``s`` of ``spring_t``/``spring_r`` (read and written), zeroed on a step without
        overlap (docs/physics.md §5).

        Walls are partners of infinite radius and mass (R* = R_i, m* = m_i) with their own material; the
        rolling ω_rel is ω_i (R_i − δ/2)/(R_i − δ) (docs/physics.md §4.0, §5).
        """
        zero = scalar(0.0)
        dw, n = wall_distance(walls.kind[k], walls.point[k], walls.axis[k], walls.radius[k], xi, lo_i)
        delta = ri - dw
        if delta <= zero:
            if sw.update_history != 0:
                spring_t[s] = vec3(zero)
                spring_r[s] = vec3(zero)
            return int(0), vec3(zero), vec3(zero), zero
        p = mat_i * tables.count + walls.material[k]
        lever_i = ri - scalar(0.5) * delta
        fc, tc, st, sr, _fn = law(
            n,
            delta,
            ri,
            mi,
            tables.e[p],
            tables.g[p],
            tables.beta[p],
            tables.mu[p],
            tables.mu_r[p],
            vi,
            lever_i * wi,
            wi * (lever_i / (ri - delta)),
            lever_i,
            spring_t[s],
            spring_r[s],
            dt,
            sw,
        )
        if sw.update_history != 0:
            spring_t[s] = st
            spring_r[s] = sr
        return int(1), fc, tc, delta / ri

    @wp.func
    def wall_sum(
        i: int,
        xi: vec3,
        lo_i: vec3,
        vi: vec3,
        wi: vec3,
        ri: scalar,
        mi: scalar,
        mat_i: int,
        walls: types.Walls,
        tables: types.PairTables,
        dt: scalar,
        sw: ContactSwitches,
        wall_spring_t: wp.array(dtype=vec3),
        wall_spring_r: wp.array(dtype=vec3),
    ):
        """Force [N] and torque [N m] of every wall on sphere i (its springs: row i of ``wall_spring_*``, one slot per
        wall; see ``wall_contact``)."""
        zero = scalar(0.0)
        fi = vec3(zero)
        ti = vec3(zero)
        for k in range(walls.count):
            hit, fc, tc, _ratio = wall_contact(k, i * walls.count + k, xi, lo_i, vi, wi, ri, mi, mat_i, walls, tables,
                                               dt, sw, wall_spring_t, wall_spring_r)
            if hit != 0:
                fi = fi + fc
                ti = ti + tc
        return fi, ti

    _wall_sums[key] = (wall_contact, wall_sum)
    return _wall_sums[key]


def make_grain_force_kernel(scalar, rolling_model: int, friction: bool, walls: bool, projectiles: bool = False,
                            half: bool = False, compensated: bool = False):
    """Return the grain force kernel specialised for one scene (docs/design.md §4).

    Args:
        scalar: ``wp.float32`` or ``wp.float64``.
        rolling_model: a ``ROLLING_*`` constant of :mod:`demwarp.kernels.contact`.
        friction: compile the tangential force and its spring.
        walls: compile the wall loop.
        projectiles: compile the contacts with the large projectiles (slots of the rows that list them; the
            reaction is summed on the projectile with atomics).
        half: the scatter loop over a half list (each pair once, the reaction added to the partner with
            atomics; ``f`` and ``t`` must be zero before the launch), else the gather loop over a full list.
        compensated: positions are x + x_lo (the mixed precision): every contact distance takes the residuals in,
            (x_i − x_j) + (x_lo_i − x_lo_j), so overlaps are not rounded to the coordinates' float32 ulp (a
            difference of neighbours' coordinates is exact in float32); else ``x_lo`` is not read (pass None).
    """
    key = (scalar, int(rolling_model), bool(friction), bool(walls), bool(projectiles), bool(half), bool(compensated))
    if key in _kernels:
        return _kernels[key]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)
    law = make_contact_law(scalar, rolling_model, friction)
    wall_contact, _wall_sum = make_wall_sum(scalar, rolling_model, friction, compensated)
    has_walls = bool(walls)
    has_residual = bool(compensated)
    # the residuals change a distance by at most √3·2⁻²⁴ ≈ 1.03e-7 per metre of |x_i|∞ + |x_j|∞ ≤ 2|x_i|∞ + reach
    # (see the pair loop); 4e-7 leaves a factor 4 to spare
    residual_slack = 4.0e-7
    has_projectiles = bool(projectiles)
    scatter = bool(half)
    has_friction = bool(friction)

    @wp.func
    def sphere_pair(
        d: vec3,
        dist: scalar,
        delta: scalar,
        ri: scalar,
        rj: scalar,
        mi: scalar,
        mj: scalar,
        vi: vec3,
        vj: vec3,
        wi: vec3,
        wj: vec3,
        p: int,
        tables: types.PairTables,
        spring_t: vec3,
        spring_r: vec3,
        dt: scalar,
        sw: ContactSwitches,
    ):
        """Contact of sphere i with sphere j (a grain or a projectile), d = x_i − x_j, overlap δ > 0:
        R* = R_i R_j/(R_i + R_j), m* = m_i m_j/(m_i + m_j), lever arms R − δ/2 (docs/physics.md §1.3, §3.1).

        Returns (n, cr_i, cr_j, force on i, torque on i, new ξ, new M_hist) for pair-table entry ``p``.
        """
        n = d / dist
        half_delta = scalar(0.5) * delta
        lever_i = ri - half_delta
        lever_j = rj - half_delta
        fc, tc, st, sr, _fn = law(
            n, delta, ri * rj / (ri + rj), mi * mj / (mi + mj), tables.e[p], tables.g[p], tables.beta[p],
            tables.mu[p], tables.mu_r[p], vi - vj, lever_i * wi + lever_j * wj, wi - wj, lever_i, spring_t,
            spring_r, dt, sw,
        )
        return n, lever_i, lever_j, fc, tc, st, sr

    @wp.func
    def body_contact(
        k: int,
        s: int,
        xi: vec3,
        lo_i: vec3,
        vi: vec3,
        wi: vec3,
        ri: scalar,
        mi: scalar,
        mat_i: int,
        bodies: types.Bodies,
        tables: types.PairTables,
        dt: scalar,
        sw: ContactSwitches,
        spring_t: wp.array(dtype=vec3),
        spring_r: wp.array(dtype=vec3),
        proj_f: wp.array(dtype=vec3),
        proj_t: wp.array(dtype=vec3),
        keep_separated: int,
    ):
        """Whether projectile k touches grain i (1 or 0), its force [N] and torque [N m] on the grain and
        δ/min(R_i, R_p); the springs are slot ``s`` (zeroed on a step apart, unless ``keep_separated``: a pair of
        spheres, as a grain pair, docs/physics.md §7.2), the reaction is added to proj_f and proj_t (§3.4, §4.0)."""
        zero = scalar(0.0)
        rp = bodies.radius[k]
        d = xi - bodies.x[k]
        if wp.static(has_residual):
            d = d + (lo_i - bodies.x_lo[k])
        dist = wp.length(d)
        delta = ri + rp - dist
        if delta <= zero:
            if sw.update_history != 0 and keep_separated == 0:
                spring_t[s] = vec3(zero)
                spring_r[s] = vec3(zero)
            return int(0), vec3(zero), vec3(zero), zero
        n, lever_i, lever_p, fc, tc, st, sr = sphere_pair(
            d, dist, delta, ri, rp, mi, bodies.mass[k], vi, bodies.v[k], wi, bodies.w[k],
            mat_i * tables.count + bodies.material[k], tables, spring_t[s], spring_r[s], dt, sw,
        )
        if sw.update_history != 0:
            spring_t[s] = st
            spring_r[s] = sr
        # reaction on the projectile: −F; torque −cr_p (n × F_t) + M, with F_t and the rolling torque M recovered
        # from the force and torque on the grain
        f_t = fc - wp.dot(fc, n) * n
        m_roll = -tc - lever_i * wp.cross(n, f_t)
        wp.atomic_add(proj_f, k, -fc)
        wp.atomic_add(proj_t, k, m_roll - lever_p * wp.cross(n, f_t))
        return int(1), fc, tc, delta / wp.min(ri, rp)

    @wp.kernel(module="unique", enable_backward=False, cuda_max_registers=FORCE_KERNEL_REGISTERS[scalar])
    def grain_forces(
        x: wp.array(dtype=vec3),
        x_lo: wp.array(dtype=vec3),
        v: wp.array(dtype=vec3),
        w: wp.array(dtype=vec3),
        radius: wp.array(dtype=scalar),
        mass: wp.array(dtype=scalar),
        material: wp.array(dtype=wp.int32),
        nbr_index: wp.array(dtype=wp.int32),
        nbr_count: wp.array(dtype=wp.int32),
        nbr_start: wp.array(dtype=wp.int32),
        slot_stride: int,
        walls: types.Walls,
        bodies: types.Bodies,
        tables: types.PairTables,
        gravity: vec3,
        dt: scalar,
        sw: ContactSwitches,
        keep_separated: int,
        overlap_limit: scalar,
        measure: int,
        # outputs (springs are read and written)
        spring_t: wp.array(dtype=vec3),
        spring_r: wp.array(dtype=vec3),
        proj_f: wp.array(dtype=vec3),
        proj_t: wp.array(dtype=vec3),
        f: wp.array(dtype=vec3),
        t: wp.array(dtype=vec3),
        max_overlap_ratio: wp.array(dtype=scalar),
        contact_count: wp.array(dtype=wp.int32),
        error: wp.array(dtype=wp.int32),
    ):
        """Total force F_i [N] and torque T_i [N m] on grain i (docs/physics.md §2-5), and its springs.

        ``tables`` holds the pair coefficients (E*, G*, β, μ, μ_r; docs/physics.md §1.2), ``walls`` the walls and
        ``bodies`` the projectiles (see :mod:`demwarp.kernels.types`).
        Springs of pairs that no longer overlap are zeroed unless ``keep_separated`` (LIGGGHTS keeps
        them until the next rebuild, docs/physics.md §7.2). A wall within reach is a slot of the row too, its partner
        index −1 − k for wall k (after the grains: see :mod:`demwarp.kernels.cells`), its springs the slot's; they are
        zeroed at once when apart (§5). So is a projectile within reach (index −1 − W − p, see ``body_contact``), its
        springs kept apart as a grain pair's.
        The walls' force is summed apart and added after the pairs', in wall order (``post_force``, docs/physics.md
        §6.2), the projectiles' after the walls'.
        With ``measure``, ``max_overlap_ratio`` gets max δ/min(R_i, R_j) and ``contact_count`` the number of
        touching pairs and wall contacts; error[ERROR_OVERLAP] is set above ``overlap_limit`` on every step.
        """
        i = wp.tid()
        xi = x[i]
        lo_i = vec3(scalar(0.0))
        slack_i = scalar(0.0)  # the residuals' share of a distance from i [m] beyond the reach's (compensated only)
        if wp.static(has_residual):
            lo_i = x_lo[i]
            slack_i = scalar(2.0 * residual_slack) * wp.max(wp.max(wp.abs(xi[0]), wp.abs(xi[1])), wp.abs(xi[2]))
        vi = v[i]
        wi = w[i]
        ri = radius[i]
        mi = mass[i]
        mat_i = material[i]
        zero = scalar(0.0)
        fi = vec3(zero)
        ti = vec3(zero)
        worst = zero
        touching = int(0)
        row = nbr_start[i]  # slot k of row i: row + k * slot_stride (see demwarp.kernels.rows)
        fw = vec3(zero)  # the walls' and the projectiles' sums, added after the pairs' (docs/physics.md §6.2)
        tw = vec3(zero)
        fp = vec3(zero)
        tp = vec3(zero)
        for k in range(nbr_count[i]):
            s = row + k * slot_stride
            j = nbr_index[s]
            if j < 0:  # wall −1 − j, or projectile −1 − j − W (a variant without them skips it: benchmarks time
                # the pairs alone)
                k_w = -1 - j
                if k_w < walls.count:
                    if wp.static(has_walls):
                        hit, fc, tc, ratio = wall_contact(k_w, s, xi, lo_i, vi, wi, ri, mi, mat_i, walls, tables, dt,
                                                          sw, spring_t, spring_r)
                        if hit != 0:
                            fw = fw + fc
                            tw = tw + tc
                            worst = wp.max(worst, ratio)
                            touching += 1
                elif wp.static(has_projectiles):
                    hit, fc, tc, ratio = body_contact(k_w - walls.count, s, xi, lo_i, vi, wi, ri, mi, mat_i, bodies,
                                                      tables, dt, sw, spring_t, spring_r, proj_f, proj_t,
                                                      keep_separated)
                    if hit != 0:
                        fp = fp + fc
                        tp = tp + tc
                        worst = wp.max(worst, ratio)
                        touching += 1
                continue
            d = xi - x[j]
            rj = radius[j]
            reach = ri + rj
            dist_sq = wp.dot(d, d)
            if wp.static(has_residual):
                # |x_lo_i − x_lo_j| ≤ √3·2⁻²⁴(|x_i|∞ + |x_j|∞), each residual below half an ulp of its coordinate:
                # only a pair within reach + that slack can touch, so only its partner's residual is gathered
                # (the pairs apart, most of the list, are decided as before: the same forces bit for bit)
                near = scalar(1.0 + residual_slack) * reach + slack_i
                if dist_sq < near * near:
                    d = d + (lo_i - x_lo[j])
                    dist_sq = wp.dot(d, d)
            dist = zero
            delta = zero
            if dist_sq < reach * reach:  # (apart is the common case: it needs no square root)
                dist = wp.sqrt(dist_sq)
                delta = reach - dist
            if delta <= zero:
                if sw.update_history != 0 and keep_separated == 0:
                    spring_t[s] = vec3(zero)
                    spring_r[s] = vec3(zero)
                continue
            n, lever_i, lever_j, fc, tc, st, sr = sphere_pair(
                d, dist, delta, ri, rj, mi, mass[j], vi, v[j], wi, w[j], mat_i * tables.count + material[j], tables,
                spring_t[s], spring_r[s], dt, sw,
            )
            fi = fi + fc
            ti = ti + tc
            if sw.update_history != 0:
                spring_t[s] = st
                spring_r[s] = sr
            worst = wp.max(worst, delta / wp.min(ri, rj))
            if wp.static(scatter):
                # reaction on j (docs/physics.md §3.4): −F, and torque −cr_j (n × F_t) + M where the torque on i is
                # −cr_i (n × F_t) − M; n × F_t = n × F, so T_j = −T_i − (cr_i + cr_j)(n × F)
                wp.atomic_add(f, j, -fc)
                if wp.static(has_friction):
                    wp.atomic_add(t, j, -tc - (lever_i + lever_j) * wp.cross(n, fc))
                else:
                    wp.atomic_add(t, j, -tc)
                touching += 1
            elif i < j:
                touching += 1
        if wp.static(has_walls):
            fi = fi + fw
            ti = ti + tw
        if wp.static(has_projectiles):
            fi = fi + fp
            ti = ti + tp
        fi = fi + mi * gravity
        if wp.static(scatter):
            wp.atomic_add(f, i, fi)
            wp.atomic_add(t, i, ti)
        else:
            f[i] = fi
            t[i] = ti
        if worst > overlap_limit:
            error[ERROR_OVERLAP] = 1
        if measure != 0:
            # (atomics on one address: only on the steps where the observables are sampled)
            if touching > 0:
                wp.atomic_add(contact_count, 0, touching)
            if worst > zero:
                wp.atomic_max(max_overlap_ratio, 0, worst)

    _kernels[key] = grain_forces
    return grain_forces
