"""Builds the model, state, contacts and solver of a scene on one device."""

from __future__ import annotations

import logging
from dataclasses import dataclass

from .errors import ConfigError

log = logging.getLogger(__name__)


def init_warp():
    """Import and initialise Warp without its banner and module-load lines (they go to stdout otherwise)."""
    import warp as wp

    if wp.config.log_level < wp.LOG_WARNING:
        wp.config.log_level = wp.LOG_WARNING
    wp.config.quiet = True
    wp.init()
    return wp


def resolve_device(name: str) -> str:
    """The Warp device of a scene's ``device`` (auto: the first CUDA device, else the CPU)."""
    wp = init_warp()
    if name == "auto":
        return "cuda:0" if wp.get_cuda_device_count() > 0 else "cpu"
    if name.startswith("cuda"):
        count = wp.get_cuda_device_count()
        index = int(name.split(":")[1]) if ":" in name else 0
        if index >= count:
            raise ConfigError([("device", f"{name} is not available ({count} CUDA device(s) found)")])
        return f"cuda:{index}"
    return "cpu"


@dataclass
class Simulation:
    """One scene, ready to run: ``model``, ``grains`` (host, initial), ``state``, ``contacts``, ``solver``."""

    scene: object
    device: str
    grains: object
    model: object
    state: object
    contacts: object
    solver: object

    @classmethod
    def from_scene(cls, scene, device=None, grains=None):
        """Build everything for ``scene`` on ``device`` (default: the scene's ``device`` key)."""
        from .contacts import Contacts
        from .grains import load_grains
        from .model import build_model
        from .solver import Solver
        from .state import State

        dev = resolve_device(device or scene.device)
        names = tuple(scene.materials)
        if grains is None:
            grains = load_grains(scene, names)
        model = build_model(scene, grains)
        density = [scene.materials[k].density for k in names]
        state = State(grains, model, density, dev)
        origin, extent = _domain_box(scene, grains, model)
        contacts = Contacts(model, state, dev, origin=origin, extent=extent)
        solver = Solver(model, state, contacts, dev, reorder_every=scene.solver.reorder_every,
                        block_steps=scene.solver.block_steps)
        log.info("%d grains on %s; %s; time step %.3g s (%.3f of the Rayleigh time)", grains.count, dev,
                 model.variant, model.time_step, model.time_step / model.rayleigh_time)
        return cls(scene, dev, grains, model, state, contacts, solver)


def _domain_box(scene, grains, model):
    """Origin and extent [m] of the region the grains live in (the container, else their bounding box)."""
    import numpy as np

    cell = 2 * model.radius_max + model.skin
    if grains.count:
        lo = grains.position.min(axis=0) - cell
        hi = grains.position.max(axis=0) + cell
    else:
        lo, hi = np.zeros(3), np.ones(3)
    c = scene.container
    if c.shape == "cylinder":
        r = 0.5 * c.diameter + cell
        lo[:2], hi[:2] = -r, r
        lo[2] = min(lo[2], -cell)
    elif c.shape == "box":
        lo[:2] = -0.5 * np.array(c.size) - cell
        hi[:2] = 0.5 * np.array(c.size) + cell
        lo[2] = min(lo[2], -cell)
    return lo, hi - lo
