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
        if grains.count == 0:
            raise ConfigError([(scene.line_of("grains"), "the scene has no grains")])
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


def remove_grains(sim: Simulation, remove) -> Simulation:
    """A new Simulation without the grains whose stable id is flagged in ``remove`` ((N,) bool).

    The survivors keep their order (new stable ids are their ranks), velocities, spins and every
    contact and wall history with other survivors; the model (time step, skin, tables) stays the
    same, and so do the step count and the time. Forces are evaluated anew at the next advance
    (without updating histories), as after LIGGGHTS' ``delete_atoms``.
    """
    import numpy as np
    import warp as wp

    from .contacts import Contacts
    from .grains import GrainSet
    from .solver import Solver
    from .state import State

    remove = np.asarray(remove, dtype=bool)
    keep = ~remove
    old_st, old_c = sim.state, sim.contacts
    h = old_st.to_host(("x", "v", "w"))
    new_id = np.full(old_st.grain_count, -1, dtype=np.int64)
    new_id[keep] = np.arange(int(keep.sum()))
    # radii and materials from the host set (full precision), motion from the device
    grains = GrainSet(position=h["x"][keep], radius=np.asarray(sim.grains.radius)[keep],
                      material=np.asarray(sim.grains.material)[keep].astype(np.int32),
                      velocity=h["v"][keep], angular_velocity=h["w"][keep])
    density = [sim.scene.materials[k].density for k in sim.model.material_names]
    state = State(grains, sim.model, density, sim.device)
    contacts = Contacts(sim.model, state, sim.device, origin=old_c.origin, extent=np.array(old_c.dims) * old_c.cell)

    # history rows in stable-id order, partners renumbered, removed partners dropped
    order = old_st.order()  # current index of each old stable id
    k_old = old_c.capacity
    counts = old_c.nbr_count.numpy()[order]
    partner = old_c.nbr_partner.numpy().reshape(-1, k_old)[order]
    spring_t = old_c.spring_t.numpy().reshape(-1, k_old, 3)[order]
    spring_r = old_c.spring_r.numpy().reshape(-1, k_old, 3)[order]
    n_new = grains.count
    rows_p = np.full((n_new, k_old), -1, dtype=np.int32)
    rows_t = np.zeros((n_new, k_old, 3))
    rows_r = np.zeros((n_new, k_old, 3))
    rows_n = np.zeros(n_new, dtype=np.int32)
    for new, old in enumerate(np.nonzero(keep)[0]):
        p = partner[old, : counts[old]]
        mapped = new_id[p]
        ok = mapped >= 0
        m = int(ok.sum())
        rows_p[new, :m] = mapped[ok]
        rows_t[new, :m] = spring_t[old, : counts[old]][ok]
        rows_r[new, :m] = spring_r[old, : counts[old]][ok]
        rows_n[new] = m
    vec = state.vec3
    np_s = np.float64 if state.scalar == wp.float64 else np.float32
    contacts._allocate_rows(k_old)
    contacts.nbr_partner = wp.array(rows_p.reshape(-1), dtype=wp.int32, device=sim.device)
    contacts.nbr_count = wp.array(rows_n, dtype=wp.int32, device=sim.device)
    contacts.spring_t = wp.array(rows_t.reshape(-1, 3).astype(np_s), dtype=vec, device=sim.device)
    contacts.spring_r = wp.array(rows_r.reshape(-1, 3).astype(np_s), dtype=vec, device=sim.device)
    w = old_c.wall_count
    if w:
        wt = old_c.wall_spring_t.numpy().reshape(-1, w, 3)[order][keep]
        wr = old_c.wall_spring_r.numpy().reshape(-1, w, 3)[order][keep]
        contacts.wall_spring_t = wp.array(wt.reshape(-1, 3), dtype=vec, device=sim.device)
        contacts.wall_spring_r = wp.array(wr.reshape(-1, 3), dtype=vec, device=sim.device)
    contacts.rebuild(state, overlapping_only=sim.model.keep_separated)
    old = sim.solver
    solver = Solver(sim.model, state, contacts, sim.device, reorder_every=old.reorder_every,
                    block_steps=old.block_steps)
    solver.step_count = old.step_count
    solver.time_origin = old.time_origin
    solver.tables.mu, solver.tables.mu_r = old.tables.mu, old.tables.mu_r
    return Simulation(sim.scene, sim.device, grains, sim.model, state, contacts, solver)
