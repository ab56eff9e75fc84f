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

from .contact import make_spring_contact
from .types import ERROR_OVERLAP, ContactSwitches, Namespace, make_types
from .walls import make_wall_geometry

_kernels = {}
_wall_sums = {}
_sphere_contacts = {}
_spheres = {}
_body_slots = {}

# Registers per thread the CUDA compiler may give the grain force kernel: 3 blocks of 256 threads per SM in float32
# (80), 2 in float64 (128). Unbounded, the kernel with walls and projectiles takes 92 (float32) and 156 (float64), so
# only 2 blocks (1 in float64) fit beside each other; the few values it spills to L1 cost less than the latency the
# missing warps would hide (H100, 10^6 grains: 0.585 -> 0.495 ms per launch; NOTES §14). No effect on the CPU.
FORCE_KERNEL_REGISTERS = {wp.float32: 80, wp.float64: 128}

# The mixed precision's residuals change a distance by at most √3·2⁻²⁴ ≈ 1.03e-7 per metre of |x_i|∞ + |x_j|∞ ≤
# 2|x_i|∞ + reach (see ``grain_pair``); 4e-7 leaves a factor 4 to spare.
RESIDUAL_SLACK = 4.0e-7


def _report(scalar):
    types = make_types(scalar)

    @wp.func
    def report(checks: types.Checks, worst: scalar, touching: int):
        """Grain i's largest δ/min(R_i, R_j) (``worst``) and its touching contacts (``touching``) into ``checks``."""
        if worst > checks.overlap_limit:
            checks.error[ERROR_OVERLAP] = 1
        if checks.measure != 0:
            # (atomics on one address: only on the steps where the observables are sampled)
            if touching > 0:
                wp.atomic_add(checks.contact_count, 0, touching)
            if worst > scalar(0.0):
                wp.atomic_max(checks.max_overlap_ratio, 0, worst)

    return report

def make_wall_sum(scalar, rolling_model: int, friction: bool, compensated: bool = False):
    """Return the ``wp.func`` pair (``wall_contact``, ``wall_sum``): one wall's contact with a sphere, and every wall's
    on a sphere (a projectile); ``compensated``: the sphere's centre is x + lo (the mixed precision's residual enters
    the distances), else ``lo`` is not read."""
    key = (scalar, int(rolling_model), bool(friction), bool(compensated))
    if key in _wall_sums:
        return _wall_sums[key]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)
    spring = make_spring_contact(scalar, rolling_model, friction)
    touch, release = spring.touch, spring.release
    wall_distance = make_wall_geometry(scalar, compensated)

    @wp.func
    def wall_contact(k: int, s: int, me: types.Sphere, walls: types.Walls, tables: types.PairTables, dt: scalar,
                     sw: ContactSwitches, springs: types.Springs):
        """Whether wall k touches sphere ``me`` (1 or 0), its force [N] and torque [N m] on the sphere, and δ/R; the
        contact's springs are slot ``s`` of ``springs``, zeroed on a step without overlap (docs/physics.md §5).

        Walls are partners of infinite radius and mass (R* = R_i, m* = m_i) with their own material and velocity
        (a moving wall's enters v_rel); the rolling ω_rel is ω_i (R_i − δ/2)/(R_i − δ) (docs/physics.md §4.0, §5).
        """
        zero = scalar(0.0)
        dw, n = wall_distance(walls, k, me.x, me.lo)
        delta = me.r - dw
        if delta <= zero:
            release(springs, s, sw, 0)
            return int(0), vec3(zero), vec3(zero), zero
        lever_i = me.r - scalar(0.5) * delta
        fc, tc = touch(n, delta, me.r, me.m, me.material * tables.count + walls.material[k], tables,
                       me.v - walls.velocity[k], lever_i * me.w, me.w * (lever_i / (me.r - delta)), lever_i, springs,
                       s, dt, sw)
        return int(1), fc, tc, delta / me.r

    @wp.func
    def wall_sum(i: int, me: types.Sphere, walls: types.Walls, tables: types.PairTables, dt: scalar,
                 sw: ContactSwitches, wall_springs: types.Springs):
        """Force [N] and torque [N m] of every wall on sphere ``me``, number i (its springs: row i of
        ``wall_springs``, one slot per wall; see ``wall_contact``)."""
        zero = scalar(0.0)
        fi = vec3(zero)
        ti = vec3(zero)
        for k in range(walls.count):
            hit, fc, tc, _ratio = wall_contact(k, i * walls.count + k, me, walls, tables, dt, sw, wall_springs)
            if hit != 0:
                fi = fi + fc
                ti = ti + tc
        return fi, ti

    _wall_sums[key] = (wall_contact, wall_sum)
    return _wall_sums[key]


def make_spheres(scalar, compensated: bool):
    """Return the namespace of ``grain`` and ``body``: grain i's or projectile k's :class:`Sphere` (``compensated``:
    with the residual of its position, else lo = 0)."""
    key = (scalar, bool(compensated))
    if key in _spheres:
        return _spheres[key]
    types = make_types(scalar)
    vec3 = wp.types.vector(3, scalar)
    Sphere = types.Sphere
    has_residual = bool(compensated)

    @wp.func
    def grain(grains: types.Grains, i: int):
        """Grain i as a sphere."""
        me = Sphere()
        me.x = grains.x[i]
        me.lo = vec3(scalar(0.0))
        if wp.static(has_residual):
            me.lo = grains.x_lo[i]
        me.v = grains.v[i]
        me.w = grains.w[i]
        me.r = grains.radius[i]
        me.m = grains.mass[i]
        me.material = grains.material[i]
        return me

    @wp.func
    def body(bodies: types.Bodies, k: int):
        """Projectile k as a sphere."""
        me = Sphere()
        me.x = bodies.x[k]
        me.lo = vec3(scalar(0.0))
        if wp.static(has_residual):
            me.lo = bodies.x_lo[k]
        me.v = bodies.v[k]
        me.w = bodies.w[k]
        me.r = bodies.radius[k]
        me.m = bodies.mass[k]
        me.material = bodies.material[k]
        return me

    _spheres[key] = Namespace(grain=grain, body=body)
    return _spheres[key]


def make_sphere_contacts(scalar, rolling_model: int, friction: bool, half: bool = False, compensated: bool = False):
    """Return the namespace of ``grain_pair`` and ``body_contact``: a grain's contact with another grain (slot of a
    neighbour row), and with a projectile; the arguments as :func:`make_grain_force_kernel`'s."""
    key = (scalar, int(rolling_model), bool(friction), bool(half), bool(compensated))
    if key in _sphere_contacts:
        return _sphere_contacts[key]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)
    spring = make_spring_contact(scalar, rolling_model, friction)
    touch, release = spring.touch, spring.release
    has_residual = bool(compensated)
    scatter = bool(half)
    has_friction = bool(friction)

    @wp.func
    def sphere_pair(me: types.Sphere, d: vec3, dist: scalar, delta: scalar, rj: scalar, mj: scalar, vj: vec3, wj: vec3,
                    p: int, tables: types.PairTables, springs: types.Springs, s: int, dt: scalar, sw: ContactSwitches):
        """Contact of sphere ``me`` (i) with sphere j (a grain or a projectile), d = x_i − x_j, overlap δ > 0:
        R* = R_i R_j/(R_i + R_j), m* = m_i m_j/(m_i + m_j), lever arms R − δ/2 (docs/physics.md §1.3, §3.1).

        Returns (n, cr_i, cr_j, force on i, torque on i) for pair-table entry ``p``; the springs of slot ``s`` updated.
        """
        n = d / dist
        half_delta = scalar(0.5) * delta
        lever_i = me.r - half_delta
        lever_j = rj - half_delta
        fc, tc = touch(n, delta, me.r * rj / (me.r + rj), me.m * mj / (me.m + mj), p, tables, me.v - vj,
                              lever_i * me.w + lever_j * wj, me.w - wj, lever_i, springs, s, dt, sw)
        return n, lever_i, lever_j, fc, tc

    @wp.func
    def body_contact(k: int, s: int, me: types.Sphere, bodies: types.Bodies, tables: types.PairTables, dt: scalar,
                     sw: ContactSwitches, springs: types.Springs, body_loads: types.Loads, keep_separated: int):
        """Whether projectile k touches grain ``me`` (1 or 0), its force [N] and torque [N m] on the grain and
        δ/min(R_i, R_p); the springs are slot ``s`` (zeroed on a step apart, unless ``keep_separated``: a pair of
        spheres, as a grain pair, docs/physics.md §7.2), the reaction is added to ``body_loads`` (§3.4, §4.0)."""
        zero = scalar(0.0)
        rp = bodies.radius[k]
        d = me.x - bodies.x[k]
        if wp.static(has_residual):
            d = d + (me.lo - bodies.x_lo[k])
        dist = wp.length(d)
        delta = me.r + rp - dist
        if delta <= zero:
            release(springs, s, sw, keep_separated)
            return int(0), vec3(zero), vec3(zero), zero
        n, lever_i, lever_p, fc, tc = sphere_pair(
            me, d, dist, delta, rp, bodies.mass[k], bodies.v[k], bodies.w[k],
            me.material * tables.count + bodies.material[k], tables, springs, s, dt, sw,
        )
        # reaction on the projectile: −F; torque −cr_p (n × F_t) + M, with F_t and the rolling torque M recovered
        # from the force and torque on the grain
        f_t = fc - wp.dot(fc, n) * n
        m_roll = -tc - lever_i * wp.cross(n, f_t)
        wp.atomic_add(body_loads.f, k, -fc)
        wp.atomic_add(body_loads.t, k, m_roll - lever_p * wp.cross(n, f_t))
        return int(1), fc, tc, delta / wp.min(me.r, rp)

    @wp.func
    def grain_pair(j: int, s: int, me: types.Sphere, slack_i: scalar, grains: types.Grains, tables: types.PairTables,
                   dt: scalar, sw: ContactSwitches, springs: types.Springs, keep_separated: int, loads: types.Loads):
        """Whether grain j touches grain ``me`` (1 or 0), its force [N] and torque [N m] on ``me`` and
        δ/min(R_i, R_j); the springs are slot ``s`` (zeroed on a step apart unless ``keep_separated``, docs/physics.md
        §7.2); the scatter loop adds the reaction to j's ``loads`` (§3.4). ``slack_i``: the residuals' share of a
        distance from i beyond the reach's (compensated only, see the kernel)."""
        zero = scalar(0.0)
        d = me.x - grains.x[j]
        rj = grains.radius[j]
        reach = me.r + rj
        dist_sq = wp.dot(d, d)
        if wp.static(has_residual):
            # |x_lo_i − x_lo_j| ≤ √3·2⁻²⁴(|x_i|∞ + |x_j|∞), each residual below half an ulp of its coordinate:
            # only a pair within reach + that slack can touch, so only its partner's residual is gathered
            # (the pairs apart, most of the list, are decided as before: the same forces bit for bit)
            near = scalar(1.0 + RESIDUAL_SLACK) * reach + slack_i
            if dist_sq < near * near:
                d = d + (me.lo - grains.x_lo[j])
                dist_sq = wp.dot(d, d)
        dist = zero
        delta = zero
        if dist_sq < reach * reach:  # (apart is the common case: it needs no square root)
            dist = wp.sqrt(dist_sq)
            delta = reach - dist
        if delta <= zero:
            release(springs, s, sw, keep_separated)
            return int(0), vec3(zero), vec3(zero), zero
        n, lever_i, lever_j, fc, tc = sphere_pair(
            me, d, dist, delta, rj, grains.mass[j], grains.v[j], grains.w[j],
            me.material * tables.count + grains.material[j], tables, springs, s, dt, sw,
        )
        if wp.static(scatter):
            # reaction on j (docs/physics.md §3.4): −F, and torque −cr_j (n × F_t) + M where the torque on i is
            # −cr_i (n × F_t) − M; n × F_t = n × F, so T_j = −T_i − (cr_i + cr_j)(n × F)
            wp.atomic_add(loads.f, j, -fc)
            if wp.static(has_friction):
                wp.atomic_add(loads.t, j, -tc - (lever_i + lever_j) * wp.cross(n, fc))
            else:
                wp.atomic_add(loads.t, j, -tc)
        return int(1), fc, tc, delta / wp.min(me.r, rj)

    _sphere_contacts[key] = Namespace(grain_pair=grain_pair, body_contact=body_contact)
    return _sphere_contacts[key]


def _body_slot(scalar, rolling_model: int, friction: bool, walls: bool, projectiles: bool, half: bool,
               compensated: bool):
    """The contact of a row's wall or projectile slot, shared by the grain force kernel (``inline``) and the body
    force kernel (``apart``): its force [N] and torque [N m] added to the walls' sums (``fw``, ``tw``) or the
    projectiles' (``fp``, ``tp``), kept apart until the pairs' are done (docs/physics.md §6.2), its δ/R to
    ``worst`` and a touching contact to ``touching``; all six returned (a slot of a kind the variant leaves out
    adds nothing)."""
    key = (scalar, int(rolling_model), bool(friction), bool(walls), bool(projectiles), bool(half), bool(compensated))
    if key in _body_slots:
        return _body_slots[key]
    types = make_types(scalar)
    vec3 = wp.types.vector(3, scalar)
    wall_contact, _wall_sum = make_wall_sum(scalar, rolling_model, friction, compensated)
    body_contact = make_sphere_contacts(scalar, rolling_model, friction, half, compensated).body_contact
    has_walls, has_projectiles = bool(walls), bool(projectiles)

    @wp.func
    def body_slot(j: int, s: int, me: types.Sphere, walls: types.Walls, bodies: types.Bodies,
                  tables: types.PairTables, dt: scalar, sw: ContactSwitches, keep_separated: int,
                  springs: types.Springs, body_loads: types.Loads, fw: vec3, tw: vec3, fp: vec3, tp: vec3,
                  worst: scalar, touching: int):
        if -1 - j < walls.count:
            if wp.static(has_walls):
                hit, fc, tc, ratio = wall_contact(-1 - j, s, me, walls, tables, dt, sw, springs)
                if hit != 0:
                    fw = fw + fc
                    tw = tw + tc
                    worst = wp.max(worst, ratio)
                    touching += 1
        elif wp.static(has_projectiles):
            hit, fc, tc, ratio = body_contact(-1 - j - walls.count, s, me, bodies, tables, dt, sw, springs,
                                              body_loads, keep_separated)
            if hit != 0:
                fp = fp + fc
                tp = tp + tc
                worst = wp.max(worst, ratio)
                touching += 1
        return fw, tw, fp, tp, worst, touching

    _body_slots[key] = body_slot
    return body_slot


def make_grain_force_kernel(scalar, rolling_model: int, friction: bool, walls: bool, projectiles: bool = False,
                            half: bool = False, compensated: bool = False, bodies_apart: bool = False):
    """Return the grain force kernel specialised for one scene (docs/design.md §4).

    Args:
        scalar: ``wp.float32`` or ``wp.float64``.
        rolling_model: a ``ROLLING_*`` constant of :mod:`demwarp.kernels.contact`.
        friction: compile the tangential force and its spring.
        walls: compile the wall loop.
        projectiles: compile the contacts with the large projectiles (slots of the rows that list them; the
            reaction is summed on the projectile with atomics).
        half: the scatter loop over a half list (each pair once, the reaction added to the partner with
            atomics; ``loads`` must be zero before the launch), else the gather loop over a full list.
        compensated: positions are x + x_lo (the mixed precision): every contact distance takes the residuals in,
            (x_i − x_j) + (x_lo_i − x_lo_j), so overlaps are not rounded to the coordinates' float32 ulp (a
            difference of neighbours' coordinates is exact in float32); else ``grains.x_lo`` is not read.
        bodies_apart: the pairs alone (``solver.body_contacts: apart``): the loop stops at a row's first wall or
            projectile slot, and :func:`make_body_force_kernel`, launched next, adds the walls, the projectiles
            and gravity. The code of those contacts then leaves this kernel, and with it the values it keeps
            across the pair loop (on CUDA, the stack frame every thread carries: benchmarks/NOTES.md §32).
    """
    key = (scalar, int(rolling_model), bool(friction), bool(walls), bool(projectiles), bool(half), bool(compensated),
           bool(bodies_apart))
    if key in _kernels:
        return _kernels[key]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)
    grain_pair = make_sphere_contacts(scalar, rolling_model, friction, half, compensated).grain_pair
    grain_sphere = make_spheres(scalar, compensated).grain
    report = _report(scalar)
    apart = bool(bodies_apart)
    has_walls, has_projectiles = bool(walls) and not apart, bool(projectiles) and not apart
    body_slot = _body_slot(scalar, rolling_model, friction, has_walls, has_projectiles, half, compensated)
    has_residual, scatter = bool(compensated), bool(half)

    @wp.kernel(module="unique", enable_backward=False, cuda_max_registers=FORCE_KERNEL_REGISTERS[scalar])
    def grain_forces(grains: types.Grains, rows: types.Rows, walls: types.Walls, bodies: types.Bodies,
                     tables: types.PairTables, gravity: vec3, dt: scalar, sw: ContactSwitches, keep_separated: int,
                     springs: types.Springs, body_loads: types.Loads, loads: types.Loads, checks: types.Checks):
        """Total force F_i [N] and torque T_i [N m] on grain i into ``loads`` (docs/physics.md §2-5), its springs, the
        projectiles' reactions into ``body_loads``, and the ``checks`` (see :class:`Checks`).

        Slot k of row i is a grain (``grain_pair``), a wall −1 − k (after the grains: see
        :mod:`demwarp.kernels.cells`; its springs zeroed at once when apart, §5) or a projectile −1 − W − p
        (``body_contact``). Springs of grain pairs apart are zeroed unless ``keep_separated`` (LIGGGHTS keeps
        them until the next rebuild, docs/physics.md §7.2). The walls' force is summed apart and added after the
        pairs', in wall order (``post_force``, §6.2), the projectiles' after the walls', then gravity.
        """
        i = wp.tid()
        me = grain_sphere(grains, i)
        zero = scalar(0.0)
        slack_i = zero  # the residuals' share of a distance from i [m] beyond the reach's (compensated only)
        if wp.static(has_residual):
            slack_i = scalar(2.0 * RESIDUAL_SLACK) * wp.max(wp.max(wp.abs(me.x[0]), wp.abs(me.x[1])), wp.abs(me.x[2]))
        fi = vec3(zero)
        ti = vec3(zero)
        fw = vec3(zero)  # the walls' and the projectiles' sums, added after the pairs' (docs/physics.md §6.2)
        tw = vec3(zero)
        fp = vec3(zero)
        tp = vec3(zero)
        worst = zero
        touching = int(0)
        row = rows.start[i]
        for k in range(rows.count[i]):
            s = row + k * rows.slot_stride
            j = rows.index[s]
            if wp.static(apart):
                if j < 0:  # (the walls' and projectiles' slots end the row)
                    break
            if j >= 0:
                hit, fc, tc, ratio = grain_pair(j, s, me, slack_i, grains, tables, dt, sw, springs,
                                                         keep_separated, loads)
                if hit != 0:
                    fi = fi + fc
                    ti = ti + tc
                    worst = wp.max(worst, ratio)
                    if wp.static(scatter) or i < j:  # (a full list holds each pair twice: counted once)
                        touching += 1
            elif wp.static(has_walls or has_projectiles):  # (a variant without walls or projectiles skips their
                fw, tw, fp, tp, worst, touching = body_slot(j, s, me, walls, bodies, tables, dt, sw,  # slots)
                                                            keep_separated, springs, body_loads, fw, tw, fp, tp,
                                                            worst, touching)
        if wp.static(has_walls):
            fi = fi + fw
            ti = ti + tw
        if wp.static(has_projectiles):
            fi = fi + fp
            ti = ti + tp
        if wp.static(not apart):
            fi = fi + me.m * gravity
        if wp.static(scatter):
            wp.atomic_add(loads.f, i, fi)
            wp.atomic_add(loads.t, i, ti)
        else:
            loads.f[i] = fi
            loads.t[i] = ti
        report(checks, worst, touching)

    _kernels[key] = grain_forces
    return grain_forces


def make_body_force_kernel(scalar, rolling_model: int, friction: bool, walls: bool, projectiles: bool = False,
                           half: bool = False, compensated: bool = False):
    """Return the kernel that follows :func:`make_grain_force_kernel` with ``bodies_apart``: each grain's contacts
    with the walls and the projectiles (the slots that end its row), added to the pairs' force and torque in
    ``loads`` after the pairs', in wall order, then the projectiles', then gravity: the order of the one-kernel sum
    (docs/physics.md §6.2), so that with a full list the loads are the same bit for bit. The arguments and the
    inputs are those of the grain force kernel (``half``: the pairs' reactions are all in ``loads`` by this launch,
    so the sum here needs no atomics). A grain without such slots reads one index and adds its weight."""
    key = ("bodies", scalar, int(rolling_model), bool(friction), bool(walls), bool(projectiles), bool(half),
           bool(compensated))
    if key in _kernels:
        return _kernels[key]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)
    grain_sphere = make_spheres(scalar, compensated).grain
    report = _report(scalar)
    has_walls, has_projectiles = bool(walls), bool(projectiles)
    body_slot = _body_slot(scalar, rolling_model, friction, has_walls, has_projectiles, half, compensated)

    @wp.kernel(module="unique", enable_backward=False, cuda_max_registers=FORCE_KERNEL_REGISTERS[scalar])
    def body_forces(grains: types.Grains, rows: types.Rows, walls: types.Walls, bodies: types.Bodies,
                    tables: types.PairTables, gravity: vec3, dt: scalar, sw: ContactSwitches, keep_separated: int,
                    springs: types.Springs, body_loads: types.Loads, loads: types.Loads, checks: types.Checks):
        """Grain i's walls, projectiles and weight added to its force [N] and torque [N m] in ``loads`` (the
        pairs' sum), its wall and projectile springs, the projectiles' reactions into ``body_loads``."""
        i = wp.tid()
        zero = scalar(0.0)
        row = rows.start[i]
        end = rows.count[i]
        first = end  # the row's first wall or projectile slot (they follow the grains)
        while first > 0:
            if rows.index[row + (first - 1) * rows.slot_stride] >= 0:
                break
            first -= 1
        fw = vec3(zero)
        tw = vec3(zero)
        fp = vec3(zero)
        tp = vec3(zero)
        if first < end:
            me = grain_sphere(grains, i)
            worst = zero
            touching = int(0)
            for k in range(first, end):
                s = row + k * rows.slot_stride
                fw, tw, fp, tp, worst, touching = body_slot(rows.index[s], s, me, walls, bodies, tables, dt, sw,
                                                            keep_separated, springs, body_loads, fw, tw, fp, tp,
                                                            worst, touching)
            report(checks, worst, touching)
        fi = loads.f[i]
        if wp.static(has_walls):
            fi = fi + fw
        if wp.static(has_projectiles):
            fi = fi + fp
        loads.f[i] = fi + grains.mass[i] * gravity
        if first < end:
            ti = loads.t[i]
            if wp.static(has_walls):
                ti = ti + tw
            if wp.static(has_projectiles):
                ti = ti + tp
            loads.t[i] = ti

    _kernels[key] = body_forces
    return body_forces


def make_force_kernels(scalar, rolling_model: int, friction: bool, walls: bool, projectiles: bool = False,
                       half: bool = False, compensated: bool = False, bodies_apart: bool = False) -> tuple:
    """The force kernels a step launches in turn, with the same inputs: the grain force kernel, and after it, where
    ``bodies_apart`` (``solver.body_contacts: apart``), the walls' and projectiles' kernel
    (:func:`make_grain_force_kernel`, :func:`make_body_force_kernel`; the arguments are theirs)."""
    args = (scalar, rolling_model, friction, walls, projectiles, half, compensated)
    if not bodies_apart:
        return (make_grain_force_kernel(*args),)
    return make_grain_force_kernel(*args, bodies_apart=True), make_body_force_kernel(*args)
