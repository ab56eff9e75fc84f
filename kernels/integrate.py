"""Velocity-Verlet integration of translation and rotation, as LIGGGHTS ``fix nve/sphere`` (docs/physics.md §6.1).

Forces are evaluated between the two half kicks, so they see x(t+Δt) and the half-step
velocities v(t+Δt/2), ω(t+Δt/2). Sphere orientation is not integrated.

Compensated drift (the ``mixed`` precision): a float32 coordinate cannot take a displacement below half its ulp
(at z = 72 mm, 3.7e-9 m: any speed below 4.7 mm/s at Δt = 8e-7 s moves nothing). There each position is carried as
a pair, x + x_lo, with x_lo the rounding residual of x: the drift adds Δt·v + x_lo to x by an error-free sum
(Knuth's TwoSum, exact whatever the magnitudes) and keeps what x could not take in x_lo. x alone, within half an
ulp of the true position, is what the contact kernels read; the residual only makes the drift exact.
"""

import warp as wp

from .types import ERROR_NONFINITE, ERROR_SPEED, Namespace

_kernels = {}

# No fused multiply-add contraction (nvcc's --fmad=false): ``integrate_between`` computes each kick's product once
# for both kicks, and the CUDA compiler then fuses other multiplies with adds than in ``integrate_final`` and
# ``integrate_initial``; without contraction the three round alike, so a block's length changes no bit on CUDA
# either. (Memory-bound kernels: integration took 0.052 ms per step of 10^6 grains on an H100 before and after.)
NO_CONTRACTION = {"fuse_fp": False}


def make_integrators(scalar, compensated: bool = False):
    """Return the namespace of ``integrate_initial``, ``integrate_final`` and ``integrate_between`` for one scalar
    type; with
    ``compensated`` the drift keeps its rounding residual in ``x_lo`` (see the module's docstring), else ``x_lo``
    is not read (pass None)."""
    key = (scalar, bool(compensated))
    if key in _kernels:
        return _kernels[key]
    vec3 = wp.types.vector(3, scalar)

    @wp.func
    def two_sum(a: vec3, b: vec3):
        """(s, e) with s = fl(a + b) and a + b = s + e exactly, per coordinate (Knuth's TwoSum: no condition on the
        magnitudes; needs the unfused, unreordered arithmetic these kernels compile with)."""
        s = a + b
        bb = s - a
        e = (a - (s - bb)) + (b - bb)
        return s, e

    @wp.func
    def drift(xi: vec3, vi: vec3, dt: scalar, x_lo: wp.array(dtype=vec3), i: int):
        """The drift x + Δt v [m], for ``initial_integrate`` and its fused form alike: with the mixed precision's
        residual an error-free sum (x_lo[i] gets the new residual), else the plain float sum."""
        if wp.static(compensated):
            xn, xe = two_sum(xi, dt * vi + x_lo[i])
            x_lo[i] = xe
            return xn
        return xi + dt * vi

    @wp.func
    def take_forces(f: wp.array(dtype=vec3), t: wp.array(dtype=vec3), i: int, zero_forces: int):
        """(f[i], t[i]), both zeroed behind when ``zero_forces`` ≠ 0: the next force kernel adds into them."""
        fi = f[i]
        ti = t[i]
        if zero_forces != 0:
            f[i] = vec3(scalar(0.0))
            t[i] = vec3(scalar(0.0))
        return fi, ti

    @wp.func
    def skin_test(xi: vec3, x_at_build: vec3, limit_sq: scalar, flag: wp.array(dtype=wp.int32)):
        """flag[0] = 1 when the grain moved more than half the skin since the last build: |x − x_at_build|² >
        limit_sq [m²] (docs/physics.md §7.1; flag zeroed before)."""
        d = xi - x_at_build
        if wp.dot(d, d) > limit_sq:
            flag[0] = 1

    @wp.func
    def check_state(xi: vec3, vi: vec3, wi: vec3, max_speed_sq: scalar, error: wp.array(dtype=wp.int32)):
        """error[ERROR_NONFINITE] = 1 when a position, velocity or angular velocity is not finite, error[ERROR_SPEED]
        = 1 when |v|² > max_speed_sq [m²/s²] (an explosion)."""
        s = wp.dot(vi, vi) + wp.dot(wi, wi) + wp.dot(xi, xi)
        if not wp.isfinite(s):
            error[ERROR_NONFINITE] = 1
        if wp.dot(vi, vi) > max_speed_sq:
            error[ERROR_SPEED] = 1

    @wp.kernel(module="unique", enable_backward=False, module_options=NO_CONTRACTION)
    def integrate_initial(
        f: wp.array(dtype=vec3),
        t: wp.array(dtype=vec3),
        inv_mass: wp.array(dtype=scalar),
        inv_inertia: wp.array(dtype=scalar),
        dt: scalar,
        zero_forces: int,
        x_at_build: wp.array(dtype=vec3),
        limit_sq: scalar,
        # outputs
        x: wp.array(dtype=vec3),
        x_lo: wp.array(dtype=vec3),
        v: wp.array(dtype=vec3),
        w: wp.array(dtype=vec3),
        flag: wp.array(dtype=wp.int32),
    ):
        """``initial_integrate``: v += Δt/2 F/m; x += Δt v; ω += Δt/2 T/I, I = 0.4 m R² (docs/physics.md §6.1).

        With ``zero_forces`` ≠ 0, f and t are zeroed once read (for a force kernel that adds into them); with
        ``limit_sq`` ≥ 0, the skin test of ``integrate_between`` on the drifted x (flag[0] = 1 when
        |x − x_at_build|² > limit_sq [m²]; flag zeroed before); with ``limit_sq`` < 0, x_at_build and flag are not
        read (pass None)."""
        i = wp.tid()
        half = scalar(0.5) * dt
        fi, ti = take_forces(f, t, i, zero_forces)
        vi = v[i] + (half * inv_mass[i]) * fi
        v[i] = vi
        xi = drift(x[i], vi, dt, x_lo, i)
        x[i] = xi
        w[i] = w[i] + (half * inv_inertia[i]) * ti
        if limit_sq >= scalar(0.0):
            skin_test(xi, x_at_build[i], limit_sq, flag)

    @wp.kernel(module="unique", enable_backward=False, module_options=NO_CONTRACTION)
    def integrate_final(
        f: wp.array(dtype=vec3),
        t: wp.array(dtype=vec3),
        inv_mass: wp.array(dtype=scalar),
        inv_inertia: wp.array(dtype=scalar),
        x: wp.array(dtype=vec3),
        dt: scalar,
        max_speed_sq: scalar,
        # outputs
        v: wp.array(dtype=vec3),
        w: wp.array(dtype=vec3),
        error: wp.array(dtype=wp.int32),
    ):
        """``final_integrate``: v += Δt/2 F/m; ω += Δt/2 T/I (docs/physics.md §6.1); flags a non-finite state.

        error[ERROR_NONFINITE] is set to 1 when a position, velocity or angular velocity is not finite, and
        error[ERROR_SPEED] when a speed exceeds sqrt(max_speed_sq) [m/s] (an explosion).
        """
        i = wp.tid()
        half = scalar(0.5) * dt
        vi = v[i] + (half * inv_mass[i]) * f[i]
        wi = w[i] + (half * inv_inertia[i]) * t[i]
        v[i] = vi
        w[i] = wi
        check_state(x[i], vi, wi, max_speed_sq, error)

    @wp.kernel(module="unique", enable_backward=False, module_options=NO_CONTRACTION)
    def integrate_between(
        f: wp.array(dtype=vec3),
        t: wp.array(dtype=vec3),
        inv_mass: wp.array(dtype=scalar),
        inv_inertia: wp.array(dtype=scalar),
        dt: scalar,
        max_speed_sq: scalar,
        x_at_build: wp.array(dtype=vec3),
        limit_sq: scalar,
        zero_forces: int,
        # outputs
        x: wp.array(dtype=vec3),
        x_lo: wp.array(dtype=vec3),
        v: wp.array(dtype=vec3),
        w: wp.array(dtype=vec3),
        error: wp.array(dtype=wp.int32),
        flag: wp.array(dtype=wp.int32),
    ):
        """The second kick of a step and the first kick and drift of the next one in one pass (the same
        arithmetic as ``integrate_final`` then ``integrate_initial``, so the same result bit for bit), with the
        checks of ``integrate_final`` on the full-step state, and the next step's skin test: flag[0] = 1 when
        |x − x_at_build|² > limit_sq [m²] (as ``integrate_initial``; flag zeroed before). With
        ``zero_forces`` ≠ 0, f and t are zeroed once read, for the next force evaluation to add into."""
        i = wp.tid()
        half = scalar(0.5) * dt
        fi, ti = take_forces(f, t, i, zero_forces)
        kick_v = half * inv_mass[i]
        kick_w = half * inv_inertia[i]
        xi = x[i]
        vi = v[i] + kick_v * fi
        wi = w[i] + kick_w * ti
        check_state(xi, vi, wi, max_speed_sq, error)
        vi = vi + kick_v * fi
        xi = drift(xi, vi, dt, x_lo, i)
        v[i] = vi
        x[i] = xi
        w[i] = wi + kick_w * ti
        skin_test(xi, x_at_build[i], limit_sq, flag)

    _kernels[key] = Namespace(integrate_initial=integrate_initial, integrate_final=integrate_final,
                              integrate_between=integrate_between)
    return _kernels[key]
