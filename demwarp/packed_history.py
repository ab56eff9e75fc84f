"""A packed copy of a contact list's history: the used slots of its rows and the wall springs its spheres hold,
side by side (see :mod:`demwarp.kernels.packing`).

Restore points keep the history this way (about a third of the rows' bytes in a settled bed), and a reordering
moves the rows through it (packed in the old order, unpacked in the new one with the partners renumbered), so
neither holds a copy of the full rows. The buffers are reused from copy to copy and grow by :data:`GROWTH` when a
copy outgrows them.
"""

from __future__ import annotations

import warp as wp

from .kernels.packing import make_packing_kernels

#: a packed buffer that is too short grows to this factor times the entries it must hold
GROWTH = 1.25


class PackedHistory:
    """The reused buffers of one packed copy of a :class:`~demwarp.contacts.Contacts`' history."""

    def __init__(self):
        self._buffers = {}

    def _buffer(self, key, dtype, length, device):
        """A buffer of at least ``length`` elements (grown by :data:`GROWTH` when it is too short)."""
        buffer = self._buffers.get(key)
        if buffer is None or buffer.dtype != dtype or buffer.shape[0] < length:
            size = max(int(length * GROWTH) if buffer is not None else int(length), 1)
            buffer = self._buffers[key] = wp.empty(size, dtype=dtype, device=device)
        return buffer

    def pack(self, contacts) -> dict:
        """Pack ``contacts``' rows and wall springs (its ``nbr_count`` and ``wall_held`` say which slots are used);
        returns the copy: the packed arrays (a ``Packed`` struct of :mod:`demwarp.kernels.packing`) and the entries
        (one host read, for the lengths)."""
        c, dev, n = contacts, contacts.device, contacts.grain_count
        kernels = make_packing_kernels(c.scalar)
        walls = c.wall_count
        offset = self._buffer("offset", wp.int32, n, dev)
        wall_kept = self._buffer("wall_kept", wp.int32, n if walls else 0, dev)
        wall_offset = self._buffer("wall_offset", wp.int32, n if walls else 0, dev)
        if n:
            wp.utils.array_scan(c.nbr_count, offset[:n], inclusive=False)
            if walls:
                wp.launch(kernels.count_kept_walls, dim=n, inputs=[c.wall_held, walls], outputs=[wall_kept],
                          device=dev)
                wp.utils.array_scan(wall_kept[:n], wall_offset[:n], inclusive=False)
            lengths = self._buffer("lengths", wp.int32, 2, dev)
            wp.launch(kernels.packed_lengths, dim=1, inputs=[c.nbr_count, offset, wall_kept, wall_offset, walls, n - 1],
                      outputs=[lengths], device=dev)
            entries, wall_entries = (int(v) for v in lengths.numpy()[:2])
        else:
            entries = wall_entries = 0
        vec3 = c.vec3
        packed = kernels.Packed()
        packed.offset, packed.wall_offset = offset, wall_offset
        packed.index = self._buffer("index", wp.int32, entries, dev)
        packed.spring_t = self._buffer("spring_t", vec3, entries, dev)
        packed.spring_r = self._buffer("spring_r", vec3, entries, dev)
        packed.wall = self._buffer("wall", wp.int32, wall_entries, dev)
        packed.wall_t = self._buffer("wall_t", vec3, wall_entries, dev)
        packed.wall_r = self._buffer("wall_r", vec3, wall_entries, dev)
        if n:
            wp.launch(kernels.pack_history, dim=n,
                      inputs=[c.nbr_count, c.nbr_start, c.slot_stride, c.nbr_index, c.spring_t, c.spring_r, c.wall_held, walls,
                              c.wall_spring_t, c.wall_spring_r],
                      outputs=[packed], device=dev)
        return {"packed": packed, "entries": entries, "wall_entries": wall_entries}

    @staticmethod
    def unpack(copy, contacts, *, perm=None, inverse=None):
        """Write a :meth:`pack` copy back into ``contacts``' rows and wall springs, whose ``nbr_count`` and
        ``wall_held`` already hold the copy's (in the target order) and whose rows are wide enough for it (the rows
        may be laid out anew since the copy: another capacity, other compact starts).

        With ``perm`` (perm[i]: the packed grain that becomes grain i) and ``inverse`` (its inverse), the copy goes
        into the new order and each partner index j becomes inverse[j].
        """
        c, dev, n = contacts, contacts.device, contacts.grain_count
        if n == 0:
            return
        kernels = make_packing_kernels(c.scalar)
        permuted = perm is not None
        perm = perm if permuted else c.nbr_count  # (not read unless permuted)
        inverse = inverse if permuted else c.nbr_count
        wp.launch(kernels.unpack_history, dim=n,
                  inputs=[c.nbr_count, c.wall_held, int(permuted), perm, inverse, c.nbr_start, c.slot_stride,
                          c.wall_count, copy["packed"]],
                  outputs=[c.nbr_index, c.spring_t, c.spring_r, c.wall_spring_t, c.wall_spring_r],
                  device=dev)

    def arrays(self) -> list:
        """The buffers held (for the memory census)."""
        return list(self._buffers.values())
