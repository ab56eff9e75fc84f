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

    def device_memory(self) -> dict:
        """Bytes of the device arrays the run holds [B], by owner: ``state``, ``contacts`` (rows, springs, walls'
        springs, flags), ``scratch`` (the rebuild's filled rows and the reordering's buffers), ``projectiles``,
        ``restore_point`` (the last-good-state copy), ``cell_grid`` (the linked cells: a head per cell, a link per
        grain) and ``total``; on CUDA also ``device_pool``, what the device's memory pool holds
        (Warp's own buffers and allocation granularity included; other simulations of the process too)."""
        import warp as wp

        s, c = self.solver, self.contacts

        def total(arrays):
            return int(sum(a.capacity for a in arrays if a is not None and a.capacity))

        out = {
            "state": total(getattr(self.state, k) for k in self.state.per_grain),
            "contacts": total(c.arrays().values()) + total([c.flag, c._count_max]),
            "scratch": total(c._scratch.values()),
            "projectiles": total(s.projectiles.arrays().values()),
            "restore_point": total(s._restore_buffers.values()),
            "cell_grid": total([c.cell_head, c.cell_next]),
        }
        out["total"] = sum(out.values())
        dev = wp.get_device(self.device)
        if dev.is_cuda and wp.is_mempool_enabled(dev):
            out["device_pool"] = int(wp.get_mempool_used_mem_current(dev))
        return out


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

    from .contacts import Contacts
    from .grainset import GrainSet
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
    contacts = Contacts(sim.model, state, sim.device, origin=old_c.origin, extent=None, dims=old_c.dims)

    # history rows of the survivors, partners renumbered and removed partners dropped (each row's valid
    # slots compacted to the front in their order, so rows stay sorted by partner id)
    rows = {k: v[keep] for k, v in old_c.history_rows(old_st).items()}
    slot = np.arange(rows["partner"].shape[1])[None, :]
    mapped = np.where(slot < rows["count"][:, None], new_id[np.maximum(rows["partner"], 0)], -1)
    valid = mapped >= 0
    front = np.argsort(~valid, axis=1, kind="stable")
    rows["count"] = valid.sum(axis=1)
    rows["partner"] = np.where(np.take_along_axis(valid, front, 1), np.take_along_axis(mapped, front, 1), 0)
    for name in ("spring_t", "spring_r"):
        compact = np.take_along_axis(rows[name], front[:, :, None], 1)
        rows[name] = np.where(np.take_along_axis(valid, front, 1)[:, :, None], compact, 0.0)
    contacts.load_history(state, rows, overlapping_only=sim.model.keep_separated)
    old = sim.solver
    solver = Solver(sim.model, state, contacts, sim.device, reorder_every=old.reorder_every,
                    block_steps=old.block_steps)
    solver.step_count = old.step_count
    solver.time_origin = old.time_origin
    solver.tables.mu, solver.tables.mu_r = old.tables.mu, old.tables.mu_r
    return Simulation(sim.scene, sim.device, grains, sim.model, state, contacts, solver)


#: initial overlaps above this fraction of the smaller radius are refused as bad input
INITIAL_OVERLAP_LIMIT = 0.1


def check_initial_overlaps(sim, limit=INITIAL_OVERLAP_LIMIT):
    """Refuse a bed whose grains overlap each other (or a wall) by more than ``limit`` of the smaller radius at
    the start: such overlaps hold elastic energy that would blow the bed apart. The largest overlap is measured on
    the device; only when it is too large are the worst pair and the count found on the host (for the message).
    demwarp does not push overlapping grains apart: the input has to be fixed."""
    import numpy as np

    from .errors import InstabilityError

    s = sim.solver
    try:
        s.setup()
        ratio = float(s.max_overlap.numpy()[0])
    except InstabilityError:  # an overlap beyond solver.max_overlap_ratio already
        ratio = float("inf")
    s.forces_valid = False  # the run's own first stage sets up again (with its friction)
    if ratio <= limit:
        return
    from scipy.spatial import cKDTree

    x, r = sim.grains.position, sim.grains.radius
    pairs = cKDTree(x).query_pairs(2 * float(r.max()), output_type="ndarray")
    where = sim.scene.line_of("grains")
    if len(pairs):
        d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
        ov = (r[pairs[:, 0]] + r[pairs[:, 1]] - d) / np.minimum(r[pairs[:, 0]], r[pairs[:, 1]])
        bad = ov > limit
        if bad.any():
            k = int(np.argmax(ov))
            raise ConfigError([(where, f"{int(bad.sum())} pairs of initial grains overlap by more than {limit:g} of "
                                       f"the smaller radius (worst: grains {pairs[k, 0]} and {pairs[k, 1]}, "
                                       f"{ov[k]:.3g}); separate them in the input")])
    raise ConfigError([(where, f"initial grains overlap the container's walls by up to {ratio:.3g} of their radius "
                               f"(more than {limit:g}); move them inside")])
