"""Shared fixtures: the Warp devices to test on, and helpers that run one collision and measure it."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from demwarp.config import load_scene
from demwarp.simulation import Simulation, init_warp

ROOT = Path(__file__).resolve().parents[1]
VALIDATION = ROOT / "scenarios" / "validation"


def _devices():
    wp = init_warp()
    devices = ["cpu"]
    if wp.get_cuda_device_count() > 0:
        devices.append("cuda:0")
    return devices


DEVICES = _devices()


@pytest.fixture(params=DEVICES)
def device(request):
    """Every available Warp device: the CPU always, CUDA where present."""
    return request.param


def scene(name, *overrides):
    """A validation scene of scenarios/validation/ with ``--set``-style overrides."""
    return load_scene(VALIDATION / name, overrides=list(overrides))


@dataclass
class Collision:
    """What one binary collision did, measured step by step (grain 0 against grain 1 or a wall)."""

    v_before: np.ndarray
    w_before: np.ndarray
    v_after: np.ndarray
    w_after: np.ndarray
    v_partner_after: np.ndarray | None
    w_partner_after: np.ndarray | None
    max_overlap: float
    max_force: float
    duration: float
    sim: Simulation


def collide(sim: Simulation, normal, *, max_steps=200000, wall=False):
    """Advance until grain 0 has touched and left its partner (grain 1, or a plane with unit ``normal``).

    Overlap is measured geometrically each step; the force is F·n on grain 0 (gravity off).
    """
    st = sim.state
    s = sim.solver
    s.setup()
    n = np.asarray(normal, dtype=float)
    order = st.order()

    def overlap(x, r):
        i = order[0]
        if wall:
            return r[i] - float(np.dot(x[i], n))
        j = order[1]
        return r[i] + r[j] - float(np.linalg.norm(x[i] - x[j]))

    r = st.radius.numpy().astype(float)
    v0 = st.v.numpy()[order[0]].astype(float)
    w0 = st.w.numpy()[order[0]].astype(float)
    touched = False
    t_in = None
    dmax = fmax = 0.0
    for _ in range(max_steps):
        s.advance(1)
        order = st.order()
        x = st.x.numpy().astype(float)
        d = overlap(x, r)
        if d > 0:
            if not touched:
                touched, t_in = True, s.time
            dmax = max(dmax, d)
            fmax = max(fmax, abs(float(np.dot(st.f.numpy()[order[0]], n))))
        elif touched:
            t_out = s.time
            v = st.v.numpy().astype(float)
            w = st.w.numpy().astype(float)
            return Collision(v0, w0, v[order[0]], w[order[0]], None if wall else v[order[1]],
                             None if wall else w[order[1]], dmax, fmax, t_out - t_in, sim)
    raise AssertionError("the collision did not end within max_steps")


def build(scene_obj, device):
    return Simulation.from_scene(scene_obj, device=device)
