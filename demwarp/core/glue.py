"""Glued grains: fixed where they are (a rough base, a hopper's held grains) and let go again (docs/physics.md §5).

A glued grain has zero velocity and spin and zero inverse mass and inertia: the integrator moves it no more, and it
touches with its own mass and radius (LIGGGHTS' ``fix freeze``, or a group left out of ``nve/sphere``). Released, it
gets back 1/m and 1/I computed as the State computes them, so a grain glued and released is the grain it was.
"""

from __future__ import annotations

import numpy as np


def _set(array, mask, values):
    now = array.numpy().copy()
    now[mask] = values[mask] if np.ndim(values) else values
    array.assign(now)


def glue_grains(state, selected) -> int:
    """Fix the grains ``selected`` ((N,) bool, stable-id order) of ``state``: v = ω = 0, 1/m = 1/I = 0. Returns
    how many."""
    mask = np.asarray(selected, dtype=bool)[state.grain_id.numpy()]  # (memory order)
    for name in ("v", "w", "inv_mass", "inv_inertia"):
        _set(getattr(state, name), mask, 0)
    return int(mask.sum())


def release_grains(state, selected, mass, inertia, velocity):
    """Let the glued grains ``selected`` ((N,) bool, stable-id order) go: 1/m and 1/I from ``mass`` [kg] and
    ``inertia`` [kg m²] ((N,) float64, stable-id order: :func:`demwarp.core.state.mass_properties`), velocity
    ``velocity`` (3,) [m/s]."""
    ids = state.grain_id.numpy()
    mask = np.asarray(selected, dtype=bool)[ids]
    _set(state.inv_mass, mask, 1.0 / np.asarray(mass, dtype=np.float64)[ids])
    _set(state.inv_inertia, mask, 1.0 / np.asarray(inertia, dtype=np.float64)[ids])
    _set(state.v, mask, np.broadcast_to(np.asarray(velocity, dtype=np.float64), (len(ids), 3)))
