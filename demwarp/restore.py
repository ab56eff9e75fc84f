"""Restore points: a copy of everything a step block changes, taken before the block, so that the solver can
go back to the last good state (after numerical trouble) or run the block again (after a row outgrew its slots).

The copies go into buffers reused from block to block. Between blocks they are idle, and a reordering may
borrow one as scratch (:meth:`RestorePoints.idle_buffer`): the next block takes a new copy anyway.
"""

from __future__ import annotations

import warp as wp


class RestorePoints:
    """The solver's last restore point and its reusable buffers."""

    def __init__(self):
        self._buffers = {}

    def take(self, live: dict, **info) -> dict:
        """Copy the ``live`` arrays (a dict key → array) into the reused buffers; returns the point (the copies and
        ``info``, e.g. the step and the rows' capacity)."""
        buffers = {}
        for key, a in live.items():
            buffer = self._buffers.get(key)
            if buffer is None or buffer.shape != a.shape or buffer.dtype != a.dtype:
                buffer = wp.empty_like(a)
            wp.copy(buffer, a)
            buffers[key] = buffer
        self._buffers = buffers
        return {"arrays": buffers, **info}

    @staticmethod
    def copy_back(point, live: dict) -> dict:
        """Copy a point's arrays back into the ``live`` ones of the same shape; returns the keys whose live array
        changed shape since (rows that grew), each with a copy of its old array to put in its place."""
        replaced = {}
        for key, buffer in point["arrays"].items():
            if live[key].shape == buffer.shape:
                wp.copy(live[key], buffer)
            else:
                replaced[key] = wp.clone(buffer)
        return replaced

    def idle_buffer(self, dtype, length):
        """A buffer of ``dtype`` and ``length`` to use as scratch between blocks (its copy is void then), or None."""
        for buffer in self._buffers.values():
            if buffer.dtype == dtype and buffer.shape == (int(length),):
                return buffer
        return None

    def arrays(self) -> list:
        """The buffers held (for the memory census)."""
        return list(self._buffers.values())
