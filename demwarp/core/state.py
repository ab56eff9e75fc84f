"""The dynamic state of the grains on the device (docs/design.md §2).

Arrays are in the current memory order, which the solver may change (spatial reordering);
``grain_id`` gives each grain's stable id, and :meth:`State.to_host` returns stable-id order.
"""

from __future__ import annotations

import math

import numpy as np
import warp as wp

from demwarp.kernels.grid import make_gather

# per-grain arrays permuted together when grains are reordered (and ``x_lo`` in the mixed precision)
PER_GRAIN = ("x", "v", "w", "f", "t", "radius", "mass", "inv_mass", "inv_inertia", "material", "grain_id")
# the per-grain arrays a step changes (the rest change only when grains are reordered, between step blocks)
MOVING = ("x", "v", "w", "f", "t")


def scalar_type(precision: str):
    """The Warp scalar of a precision name: float64 for "float64", float32 for "float32" and "mixed"."""
    return wp.float64 if precision == "float64" else wp.float32


def compensated(precision: str) -> bool:
    """Whether positions carry a rounding residual (``precision: mixed``): x + x_lo is the position, each drift
    adds Δt·v to it by an error-free sum (TwoSum), so displacements below half an ulp of x are kept."""
    return precision == "mixed"


def split_positions(position, np_scalar):
    """(x, x_lo): float64 positions [m] as the nearest ``np_scalar`` value and the rest (zero in float64)."""
    position = np.asarray(position, dtype=np.float64)
    hi = position.astype(np_scalar)
    return hi, (position - hi.astype(np.float64)).astype(np_scalar)


def mass_properties(radius, material, material_density) -> tuple:
    """Mass m = ρ (4/3) π R³ [kg] and moment of inertia I = 0.4 m R² [kg m²] of spheres (float64, (N,)): the State's
    (and a released grain's, :meth:`demwarp.core.solver.Solver.release`) from ``radius`` [m], ``material`` (indices)
    and the density of each material [kg/m³]."""
    r = np.asarray(radius, dtype=np.float64)
    density = np.asarray(material_density, dtype=np.float64)[np.asarray(material)] if len(r) else np.zeros(0)
    mass = density * (4.0 / 3.0) * math.pi * r**3
    return mass, 0.4 * mass * r * r


class State:
    """Grain arrays on the device.

    Attributes:
        x: position [m], (N,) vec3.
        x_lo: the rounding residual of ``x`` [m], (N,) vec3, in the mixed precision (the position is x + x_lo);
            None otherwise.
        v: velocity [m/s], (N,) vec3 (half-step between the two kicks of a step).
        w: angular velocity [rad/s], (N,) vec3.
        f: total force [N], (N,) vec3, of the last force evaluation.
        t: total torque [N m], (N,) vec3.
        radius: [m], (N,); mass: [kg]; inv_mass: [1/kg]; inv_inertia: 1/(0.4 m R²) [1/(kg m²)].
        material: material index, (N,) int32.
        grain_id: stable id, (N,) int32.
    """

    def __init__(self, grains, model, material_density, device):
        self.device = device
        self.scalar = scalar_type(model.precision)
        self.vec3 = wp.types.vector(3, self.scalar)
        np_scalar = np.float64 if self.scalar == wp.float64 else np.float32
        n = grains.count
        self.grain_count = n
        r = grains.radius
        mass, inertia = mass_properties(r, grains.material, material_density)

        def vec(a):
            return wp.array(np.asarray(a, dtype=np_scalar).reshape(n, 3), dtype=self.vec3, device=device)

        def sca(a):
            return wp.array(np.asarray(a, dtype=np_scalar).reshape(n), dtype=self.scalar, device=device)

        self.compensated = compensated(model.precision)
        x, x_lo = split_positions(np.asarray(grains.position).reshape(n, 3), np_scalar)
        self.x = vec(x)
        self.x_lo = vec(x_lo) if self.compensated else None
        #: the per-grain arrays a reordering permutes, and those a step changes (restore points)
        self.per_grain = PER_GRAIN + (("x_lo",) if self.compensated else ())
        self.moving = MOVING + (("x_lo",) if self.compensated else ())
        self.v = vec(grains.velocity)
        self.w = vec(grains.angular_velocity)
        self.f = vec(np.zeros((n, 3)))
        self.t = vec(np.zeros((n, 3)))
        self.radius = sca(r)
        self.mass = sca(mass)
        self.inv_mass = sca(1.0 / mass if n else mass)
        self.inv_inertia = sca(1.0 / inertia if n else inertia)
        self.material = wp.array(grains.material.astype(np.int32), dtype=wp.int32, device=device)
        self.grain_id = wp.array(np.arange(n, dtype=np.int32), dtype=wp.int32, device=device)

    def load_exact(self, arrays: dict, memory_order):
        """Take exact arrays (by attribute name, stable-id order, the run's precision) in the memory order
        ``memory_order`` (the stable id at each memory index): a checkpoint's state, bit for bit."""
        memory = np.asarray(memory_order)
        for name, values in arrays.items():
            dst = getattr(self, name)
            dst.assign(wp.array(np.asarray(values)[memory], dtype=dst.dtype, device=self.device))
        self.grain_id.assign(wp.array(memory.astype(np.int32), dtype=wp.int32, device=self.device))

    def order(self) -> np.ndarray:
        """For each stable id, the grain's current index: (N,) int."""
        ids = self.grain_id.numpy()
        inv = np.empty_like(ids)
        inv[ids] = np.arange(ids.size)
        return inv

    def to_host(self, names=("x", "v", "w")) -> dict:
        """Copies of the named arrays, in stable-id order, as float64 numpy arrays (``x``: x + x_lo, the whole
        position, in the mixed precision)."""
        ids = self.grain_id.numpy()
        out = {}
        for name in names:
            a = getattr(self, name).numpy()
            if name == "x" and self.x_lo is not None:
                a = a.astype(np.float64) + self.x_lo.numpy()
            b = np.empty_like(a, dtype=np.float64 if a.dtype.kind == "f" else a.dtype)
            b[ids] = a
            out[name] = b
        return out


def permute_in_place(array, perm, width, scratch):
    """Row i (``width`` slots side by side) of ``array`` becomes its row perm[i], through a buffer of
    ``scratch(dtype, length)`` (the array keeps its memory, so captured graphs stay valid)."""
    n = perm.shape[0]
    kernels = make_gather(array.dtype)
    gather, gather_rows = kernels.gather, kernels.gather_rows
    buffer = scratch(array.dtype, array.shape[0])
    if width == 1:
        wp.launch(gather, dim=n, inputs=[array, perm], outputs=[buffer], device=array.device)
    else:
        wp.launch(gather_rows, dim=(n, width), inputs=[array, perm, width, 1], outputs=[buffer],
                  device=array.device)
    wp.copy(array, buffer)
