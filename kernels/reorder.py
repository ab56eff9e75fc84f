"""Spatial reordering of the grains: sort keys by cell, the permutation's inverse, and the gathers that move
per-grain arrays and rows with it (a reordering keeps neighbours near in memory; ids and histories move along)."""

import warp as wp

from .cells import make_cell_kernels
from .types import Namespace, make_types

_kernels = {}


def make_reorder_kernels(scalar):
    """Return ``cell_keys`` and ``invert_permutation`` for one scalar type, as a namespace (the rows move and their
    partners are renumbered through a packed copy, :mod:`demwarp.kernels.packing`)."""
    if scalar in _kernels:
        return _kernels[scalar]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)
    cell_index = make_cell_kernels(scalar).cell_index

    @wp.kernel(module="unique", enable_backward=False)
    def cell_keys(
        x: wp.array(dtype=vec3),
        box: types.GridBox,
        # outputs
        keys: wp.array(dtype=wp.int32),
        values: wp.array(dtype=wp.int32),
    ):
        """Sort key of a grain for spatial reordering: its cell's linear index (z-major), clamped to the box."""
        i = wp.tid()
        c = (x[i] - box.origin) * box.inv_cell
        cx = wp.clamp(int(wp.floor(c[0])), 0, box.dim_x - 1)
        cy = wp.clamp(int(wp.floor(c[1])), 0, box.dim_y - 1)
        cz = wp.clamp(int(wp.floor(c[2])), 0, box.dim_z - 1)
        keys[i] = cell_index(cx, cy, cz, box.dim_x, box.dim_y)
        values[i] = i

    @wp.kernel(module="unique", enable_backward=False)
    def invert_permutation(
        perm: wp.array(dtype=wp.int32),
        # outputs
        inverse: wp.array(dtype=wp.int32),
    ):
        """inverse[perm[i]] = i: the new index of the grain that was at index perm[i]."""
        i = wp.tid()
        inverse[perm[i]] = i

    _kernels[scalar] = Namespace(cell_keys=cell_keys, invert_permutation=invert_permutation)
    return _kernels[scalar]


_gathers = {}


def make_gather(dtype):
    """Return the kernels that permute a per-grain array and per-grain rows of one width by ``perm``, as a
    namespace (``gather``, ``gather_rows``; slot k of row i is ``i * row_stride + k * slot_stride``)."""
    if dtype in _gathers:
        return _gathers[dtype]

    @wp.kernel(module="unique", enable_backward=False)
    def gather(
        src: wp.array(dtype=dtype),
        perm: wp.array(dtype=wp.int32),
        # outputs
        dst: wp.array(dtype=dtype),
    ):
        """dst[i] = src[perm[i]]: grain i of the new order is grain perm[i] of the old one."""
        i = wp.tid()
        dst[i] = src[perm[i]]

    @wp.kernel(module="unique", enable_backward=False)
    def gather_rows(
        src: wp.array(dtype=dtype),
        perm: wp.array(dtype=wp.int32),
        row_stride: int,
        slot_stride: int,
        # outputs
        dst: wp.array(dtype=dtype),
    ):
        """Row i of dst = row perm[i] of src (launched over (rows, slots))."""
        i, k = wp.tid()
        dst[i * row_stride + k * slot_stride] = src[perm[i] * row_stride + k * slot_stride]

    _gathers[dtype] = Namespace(gather=gather, gather_rows=gather_rows)
    return _gathers[dtype]
