"""Reductions over grains for the observables and the stability checks (kinetic energy, overlap, contacts)."""

import warp as wp

_kernels = {}


def make_reductions(scalar):
    """Return the reduction kernels for one scalar type (``kinetic_energy``, ``max_displacement``)."""
    if scalar in _kernels:
        return _kernels[scalar]
    vec3 = wp.types.vector(3, scalar)

    @wp.kernel(module="unique", enable_backward=False)
    def kinetic_energy(
        v: wp.array(dtype=vec3),
        w: wp.array(dtype=vec3),
        mass: wp.array(dtype=scalar),
        inv_inertia: wp.array(dtype=scalar),
        # outputs
        energy: wp.array(dtype=wp.float64),
    ):
        """Kinetic energy [J]: energy[0] += ½ m v², energy[1] += ½ I ω² (I = 0.4 m R²), in float64 (a glued grain,
        1/I = 0, does not turn)."""
        i = wp.tid()
        et = wp.float64(scalar(0.5) * mass[i] * wp.dot(v[i], v[i]))
        er = wp.float64(0.0)
        if inv_inertia[i] > scalar(0.0):
            er = wp.float64(scalar(0.5) * wp.dot(w[i], w[i]) / inv_inertia[i])
        wp.atomic_add(energy, 0, et)
        wp.atomic_add(energy, 1, er)

    @wp.kernel(module="unique", enable_backward=False)
    def max_displacement(
        x: wp.array(dtype=vec3),
        x_ref: wp.array(dtype=vec3),
        # outputs
        out: wp.array(dtype=scalar),
    ):
        """out[0] = max |x − x_ref| [m] (displacement since the last neighbour build, docs/physics.md §7.1)."""
        i = wp.tid()
        wp.atomic_max(out, 0, wp.length(x[i] - x_ref[i]))

    class _Reductions:
        pass

    r = _Reductions()
    r.kinetic_energy = kinetic_energy
    r.max_displacement = max_displacement
    _kernels[scalar] = r
    return r
