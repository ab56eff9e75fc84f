"""Restore points: a copy of everything a step block changes, taken before the block, so that the solver can
go back to the last good state (after numerical trouble) or run the block again (after a row outgrew its slots).

The per-grain arrays are copied whole; the contact history's rows (the walls' and projectiles' slots with them) are
packed (only the used slots and the springs held, :class:`~demwarp.core.packed_history.PackedHistory`). The copies go into buffers reused
from block to block. Between blocks they are idle, and a reordering may borrow them as scratch
(:meth:`RestorePoints.idle_buffer`, :attr:`RestorePoints.history`): the next block takes a new copy anyway.
"""

from __future__ import annotations

import warp as wp

from .packed_history import PackedHistory


class RestorePoints:
    """The solver's last restore point and its reusable buffers."""

    def __init__(self):
        self._buffers = {}
        #: the packed contact history's buffers (lent to reorderings between blocks)
        self.history = PackedHistory()

    def take(self, live: dict, contacts, **info) -> dict:
        """Copy the ``live`` arrays (a dict key → array) into the reused buffers and pack ``contacts``' history;
        returns the point (the copies, the packed history and ``info``, e.g. the step and the rows' capacity)."""
        buffers = {}
        for key, a in live.items():
            buffer = self._buffers.get(key)
            if buffer is None or buffer.shape != a.shape or buffer.dtype != a.dtype:
                buffer = wp.empty_like(a)
            wp.copy(buffer, a)
            buffers[key] = buffer
        self._buffers = buffers
        return {"arrays": buffers, "history": self.history.pack(contacts), **info}

    @staticmethod
    def copy_back(point, live: dict, contacts):
        """Copy a point's arrays back into the ``live`` ones and its history into ``contacts``' rows: they are laid
        out as they were for the point's block (rows grow and compact rows are laid out between blocks only)."""
        for key, buffer in point["arrays"].items():
            wp.copy(live[key], buffer)
        PackedHistory.unpack(point["history"], contacts)

    def idle_buffer(self, dtype, length):
        """A buffer of ``dtype`` and ``length`` to use as scratch between blocks (its copy is void then), or None."""
        for buffer in self._buffers.values():
            if buffer.dtype == dtype and buffer.shape == (int(length),):
                return buffer
        return None

    def arrays(self) -> list:
        """The buffers held (for the memory census)."""
        return list(self._buffers.values()) + self.history.arrays()
