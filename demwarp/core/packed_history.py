"""A packed copy of a contact list's history: the used slots of its rows side by side, grains' and walls', with the
springs that are not zero (see :mod:`demwarp.kernels.packing`).

Restore points keep the history this way (about a third of the rows' bytes in a settled bed), and a reordering
moves the rows through it (packed in the old order, unpacked in the new one with the partners renumbered), so
neither holds a copy of the full rows. The buffers are reused from copy to copy and grow by :data:`GROWTH` when a
copy outgrows them.
"""

from __future__ import annotations

import warp as wp

from ..kernels.packing import make_packing_kernels

#: a packed buffer that is too short grows to this factor times the entries it must hold
GROWTH = 1.25


class PackedHistory:
    """The reused buffers of one packed copy of a :class:`~demwarp.core.contacts.Contacts`' history."""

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
        """Pack ``contacts``' rows (its ``nbr_count`` says which slots are used; only the springs that are not zero are
        kept); returns the copy: the packed arrays (a ``Packed`` struct of :mod:`demwarp.kernels.packing`), the
        ``entries`` (partners) and the ``springs`` kept (one host read, for the lengths)."""
        c, dev, n = contacts, contacts.device, contacts.grain_count
        kernels = make_packing_kernels(c.scalar)
        offset = self._buffer("offset", wp.int32, n, dev)
        spring_offset = self._buffer("spring_offset", wp.int32, n, dev)
        entries = springs = 0
        if n:
            held = c.refresh_buffers()[1]  # (the rebuild's counts: free whenever a copy is taken)
            wp.launch(kernels.count_held, dim=n, inputs=[c.nbr_count, c.nbr_start, c.slot_stride, c.spring_t, c.spring_r],
                      outputs=[held], device=dev)
            wp.utils.array_scan(c.nbr_count, offset[:n], inclusive=False)
            wp.utils.array_scan(held, spring_offset[:n], inclusive=False)
            lengths = self._buffer("lengths", wp.int32, 2, dev)
            wp.launch(kernels.packed_lengths, dim=1, inputs=[c.nbr_count, offset, held, spring_offset, n - 1],
                      outputs=[lengths], device=dev)
            entries, springs = (int(v) for v in lengths.numpy()[:2])
        packed = kernels.Packed()
        packed.offset, packed.spring_offset = offset, spring_offset
        packed.index = self._buffer("index", wp.int32, entries, dev)
        packed.spring_t = self._buffer("spring_t", c.vec3, springs, dev)
        packed.spring_r = self._buffer("spring_r", c.vec3, springs, dev)
        if n:
            wp.launch(kernels.pack_history, dim=n,
                      inputs=[c.nbr_count, c.nbr_start, c.slot_stride, c.nbr_index, c.spring_t, c.spring_r],
                      outputs=[packed], device=dev)
        return {"packed": packed, "entries": entries, "springs": springs}

    @staticmethod
    def unpack(copy, contacts, *, perm=None, inverse=None):
        """Write a :meth:`pack` copy back into ``contacts``' rows, whose ``nbr_count`` already holds the copy's (in the
        target order) and whose rows are wide enough for it (the rows may be laid out anew since the copy: another
        capacity, other compact starts).

        With ``perm`` (perm[i]: the packed grain that becomes grain i) and ``inverse`` (its inverse), the copy goes
        into the new order and each grain partner's index j becomes inverse[j].
        """
        c, dev, n = contacts, contacts.device, contacts.grain_count
        if n == 0:
            return
        kernels = make_packing_kernels(c.scalar)
        permuted = perm is not None
        perm = perm if permuted else c.nbr_count  # (not read unless permuted)
        inverse = inverse if permuted else c.nbr_count
        wp.launch(kernels.unpack_history, dim=n,
                  inputs=[c.nbr_count, int(permuted), perm, inverse, c.nbr_start, c.slot_stride, copy["packed"]],
                  outputs=[c.nbr_index, c.spring_t, c.spring_r], device=dev)

    def arrays(self) -> list:
        """The buffers held (for the memory census)."""
        return list(self._buffers.values())
