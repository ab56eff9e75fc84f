"""Large projectiles: their wall contacts, gravity and the sampling of their trajectory.

A projectile's grain contacts are summed by the grain force kernel (``demwarp.kernels.forces``),
which leaves the total grain contact force and torque in ``proj_f``/``proj_t``; the kernel here
keeps those as the contact observables and adds the walls and gravity. Projectiles are integrated
by the same velocity-Verlet kernels as the grains (``demwarp.kernels.integrate``).
"""

import warp as wp

from .forces import make_spheres, make_wall_sum
from .types import ContactSwitches, Namespace, make_types

_kernels = {}


def make_projectile_kernels(scalar, rolling_model: int, friction: bool, compensated: bool = False,
                            residual_contacts: bool = False):
    """Return the namespace of ``walls_gravity`` and ``record_sample`` for one scalar type and switches (``compensated``: the
    positions carry a residual ``x_lo``, recorded as a sixth field of each sample, see ``integrate``;
    ``residual_contacts``: the wall distances take it in)."""
    key = (scalar, int(rolling_model), bool(friction), bool(compensated), bool(residual_contacts))
    if key in _kernels:
        return _kernels[key]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)
    _wall_contact, wall_sum = make_wall_sum(scalar, rolling_model, friction, residual_contacts)
    body_sphere = make_spheres(scalar, residual_contacts).body

    @wp.kernel(module="unique", enable_backward=False)
    def projectile_walls_gravity(
        bodies: types.Bodies,
        walls: types.Walls,
        tables: types.PairTables,
        gravity: vec3,
        dt: scalar,
        sw: ContactSwitches,
        # outputs (f, t hold the grains' contact sum on entry and the total on exit)
        wall_springs: types.Springs,
        f: wp.array(dtype=vec3),
        t: wp.array(dtype=vec3),
        contact_f: wp.array(dtype=vec3),
        contact_t: wp.array(dtype=vec3),
    ):
        """Projectile k: keeps the grains' contact force [N] and torque [N m] (gravity excluded, the
        ``/observables/projectile/force`` of docs/design.md §7), then adds its wall contacts and gravity."""
        k = wp.tid()
        fw, tw = wall_sum(k, body_sphere(bodies, k), walls, tables, dt, sw, wall_springs)
        contact_f[k] = f[k]
        contact_t[k] = t[k]
        f[k] = f[k] + fw + bodies.mass[k] * gravity
        t[k] = t[k] + tw

    @wp.kernel(module="unique", enable_backward=False)
    def record_sample(
        slot: int,
        x: wp.array(dtype=vec3),
        x_lo: wp.array(dtype=vec3),
        v: wp.array(dtype=vec3),
        w: wp.array(dtype=vec3),
        contact_f: wp.array(dtype=vec3),
        contact_t: wp.array(dtype=vec3),
        # outputs
        samples: wp.array(dtype=vec3, ndim=3),
    ):
        """samples[slot, k] = (position, velocity, angular velocity, contact force, contact torque) of
        projectile k: a device buffer flushed to the host once per step block (compensated: the position's residual
        x_lo in field 5)."""
        k = wp.tid()
        samples[slot, k, 0] = x[k]
        samples[slot, k, 1] = v[k]
        samples[slot, k, 2] = w[k]
        samples[slot, k, 3] = contact_f[k]
        samples[slot, k, 4] = contact_t[k]
        if wp.static(compensated):
            samples[slot, k, 5] = x_lo[k]

    _kernels[key] = Namespace(walls_gravity=projectile_walls_gravity, record_sample=record_sample)
    return _kernels[key]
