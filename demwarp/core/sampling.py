"""The projectiles' trajectory samples: recorded on the device every few steps, read by the host once per block.

A sample is the state of each projectile at the end of a step: position [m], velocity [m/s], angular velocity
[rad/s], and the grains' contact force [N] and torque [N m] on it (the fields of
:data:`demwarp.io.schema.PROJECTILE_FIELDS`). In the mixed precision the position's residual is recorded too and
added back on the host, so the samples carry the whole position.
"""

from __future__ import annotations

import numpy as np
import warp as wp


class ProjectileSampler:
    """Samples of the projectiles every ``every`` steps (0: never) into a device buffer of one block's samples.

    Attributes:
        samples: host samples not yet taken, a list of (step, time [s], (P, 5, 3) float64 array).
    """

    def __init__(self, projectiles, record_kernel, *, every: int, block_steps: int, compensated: bool, device):
        self.projectiles = projectiles
        self.kernel = record_kernel
        self.every = int(every) if projectiles.count else 0
        self.device = device
        self.samples = []
        self._last = None
        self._slot = 0
        self._steps = []
        self._buffer = None
        if self.every:
            slots = block_steps // self.every + 2
            fields = 6 if compensated else 5  # (the position's residual last)
            self._buffer = wp.zeros((slots, projectiles.count, fields), dtype=projectiles.vec3, device=device)

    @property
    def buffer(self):
        """The device buffer (an array a captured block writes into), or None."""
        return self._buffer

    def steps_in(self, first: int, steps: int) -> list:
        """Steps in (first, first + steps] at which the projectiles are sampled."""
        if not self.every:
            return []
        return list(range((first // self.every + 1) * self.every, first + steps + 1, self.every))

    def record(self, slot: int):
        """Launch the recording of the projectiles' state into ``slot`` of the device buffer (no host read)."""
        pj = self.projectiles
        wp.launch(self.kernel, dim=pj.count, inputs=[slot, pj.x, pj.x_lo, pj.v, pj.w, pj.contact_f, pj.contact_t],
                  outputs=[self._buffer], device=self.device)

    @property
    def next_slot(self) -> int:
        """The buffer slot the next block's first sample goes to."""
        return self._slot

    def recorded(self, first: int, steps: int):
        """A block of ``steps`` steps from ``first`` recorded its samples after :attr:`next_slot`."""
        self._steps += self.steps_in(first, steps)
        self._slot = len(self._steps)

    def void(self):
        """Forget the samples recorded since the last drain (the block they belong to is run again)."""
        self._slot, self._steps = 0, []

    def drain(self, time_origin: float, dt: float):
        """Copy the recorded samples to :attr:`samples` (one host read), the position with its residual."""
        if not self._slot:
            return
        raw = self._buffer.numpy()[: self._slot]
        data = raw[:, :, :5].astype(np.float64)
        if raw.shape[2] == 6:  # the whole position: x + x_lo
            data[:, :, 0] += raw[:, :, 5]
        for k, step in enumerate(self._steps):
            self.samples.append((step, time_origin + step * dt, data[k]))
        self.void()

    def take(self) -> list:
        """The host samples so far (handed to a writer): :attr:`samples` empties, the last is kept for
        :meth:`last`."""
        taken, self.samples = self.samples, []
        if taken:
            self._last = taken[-1]
        return taken

    def last(self):
        """The last sample taken, (step, time [s], (P, 5, 3) array), or None."""
        return self._last
