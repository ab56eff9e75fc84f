"""One simulation on one device, and the one place that assembles it (:func:`assemble`).

A :class:`Simulation` is a scene's model, state, contacts and solver. Every way to make one goes through
:func:`assemble`: a scene's first one (:meth:`Simulation.from_scene`), the trimmed bed (:func:`remove_grains`)
and a checkpoint's exact state (:func:`restore`). It also resolves the scene's
``auto`` settings on the device and writes the resolved scene once, and, for a fresh scene, checks the initial
overlaps before anything is written.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

log = logging.getLogger(__name__)

#: initial overlaps above this fraction of the smaller radius are refused as bad input
INITIAL_OVERLAP_LIMIT = 0.1


_warp_ready = []  # (one entry once Warp is initialised)

#: the line Warp's native library prints to stderr on a machine without a CUDA driver (every CPU run)
NO_DRIVER_WARNING = "Could not find or load the NVIDIA CUDA driver"


def init_warp():
    """Import and initialise Warp without its banner and module-load lines (they go to stdout otherwise), and
    without the native library's "could not find the CUDA driver" warning on a machine without one (every CPU run
    printed it; ``device: auto`` says at the info level where the run goes instead)."""
    import warp as wp

    wp.config.log_level = max(wp.config.log_level, wp.LOG_WARNING)
    if not _warp_ready:
        _init_filtering_stderr(wp)
        _warp_ready.append(True)
    return wp


def _init_filtering_stderr(wp):
    """``wp.init()`` with file descriptor 2 caught (the native library writes there, below Python's sys.stderr),
    every line but :data:`NO_DRIVER_WARNING` passed on."""
    import os
    import sys
    import tempfile

    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):  # no usable fd 2 (an embedded interpreter): initialise as is
        wp.init()
        return
    with tempfile.TemporaryFile() as caught:
        os.dup2(caught.fileno(), 2)
        try:
            wp.init()
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        caught.seek(0)
        text = caught.read().decode("utf-8", errors="replace")
    for line in text.splitlines(keepends=True):
        if NO_DRIVER_WARNING in line:
            log.debug("Warp found no CUDA driver on this machine")
        else:
            sys.stderr.write(line)


def resolve_device(name: str) -> str:
    """The Warp device of a scene's ``device`` (auto: the first CUDA device, else the CPU)."""
    wp = init_warp()
    if name == "auto":
        if wp.get_cuda_device_count() > 0:
            return "cuda:0"
        log.info("device auto: no CUDA device on this machine, the run goes on the CPU")
        return "cpu"
    if name.startswith("cuda"):
        count = wp.get_cuda_device_count()
        index = int(name.split(":")[1]) if ":" in name else 0
        if index >= count:
            raise ConfigError([("device", f"{name} is not available ({count} CUDA device(s) found)")])
        return f"cuda:{index}"
    return "cpu"


@dataclass
class Grid:
    """The box of the contacts' cell grid: ``origin`` [m] and ``extent`` [m], or the ``dims`` of an earlier grid
    (kept through a trim and a resume: the reordering keys, so the memory order, follow it)."""

    origin: np.ndarray
    extent: np.ndarray | None = None
    dims: tuple | None = None


@dataclass
class History:
    """Contact history to install: ``rows`` in the layout of :meth:`demwarp.core.contacts.Contacts.history_rows`
    (stable-id order). With ``x_at_build`` [m] and ``rebuilds`` the rows are the list itself, exactly as it was (a
    resume); without, the list is rebuilt and every pair still listed finds its springs again (a trim)."""

    rows: dict
    x_at_build: np.ndarray | None = None
    rebuilds: int | None = None


@dataclass
class ExactState:
    """A state given exactly, in the run's precision: ``arrays`` by :class:`~demwarp.core.state.State` attribute name in
    stable-id order, and ``memory_order`` (the stable id at each memory index)."""

    arrays: dict
    memory_order: np.ndarray


@dataclass
class Simulation:
    """One scene, ready to run: ``model``, ``grains`` (host, initial), ``state``, ``contacts``, ``solver``, and
    ``resolved`` (the scene with every default and ``auto`` setting filled in: what ``scene.yaml`` holds)."""

    scene: object
    device: str
    grains: object
    model: object
    state: object
    contacts: object
    solver: object
    resolved: dict

    @classmethod
    def from_scene(cls, scene, device=None, grains=None, *, check_overlaps=False, needs=None):
        """Build everything for ``scene`` on ``device`` (default: the scene's ``device`` key); ``check_overlaps``
        refuses initial grains that overlap beyond :data:`INITIAL_OVERLAP_LIMIT` (a run's first assembly);
        ``needs``: what the run's stages add to the model (:class:`demwarp.core.model.StageNeeds`; None: nothing)."""
        from .grains import load_grains
        from .input_checks import check_generated_bed, check_grains, check_resources

        dev = resolve_device(device or scene.device)
        if grains is None:
            check_generated_bed(scene, dev)  # (before a single grain is generated)
            grains = load_grains(scene, tuple(scene.materials))
        if grains.count == 0:
            raise ConfigError([(scene.line_of("grains"), "the scene has no grains")])
        check_grains(scene, grains, scene.solver.max_speed)
        d = 2.0 * grains.radius
        check_resources(scene, dev, grains.count, float(d.mean()), float(d.max()))
        return assemble(scene, grains, dev, check_overlaps=check_overlaps, needs=needs)

    @property
    def scene_yaml(self) -> str:
        """The resolved scene as YAML text."""
        from ..config import dump_yaml

        return dump_yaml(self.resolved)

    def device_memory(self) -> dict:
        """Bytes of the device arrays the run holds [B], by owner: ``state``, ``contacts`` (rows, springs, walls'
        springs, flags), ``scratch`` (the rebuild's filled rows and the reordering's buffers), ``projectiles``,
        ``restore_point`` (the last-good-state copy), ``cell_grid`` (the linked cells: a head per cell, a link per
        grain) and ``total``; on CUDA also ``device_pool``, what the device's memory pool holds (Warp's own buffers
        and allocation granularity included; other simulations of the process too)."""
        import warp as wp

        def total(arrays):
            return int(sum(a.capacity for a in arrays if a is not None and a.capacity))

        solver = self.solver.memory_arrays()
        contacts = self.contacts.memory()
        out = {
            "state": total(getattr(self.state, k) for k in self.state.per_grain),
            "contacts": contacts["contacts"],
            "scratch": contacts["scratch"],
            "projectiles": total(solver["projectiles"]),
            "restore_point": total(solver["restore_point"]),
            "cell_grid": contacts["cell_grid"],
        }
        out["total"] = sum(out.values())
        dev = wp.get_device(self.device)
        if dev.is_cuda and wp.is_mempool_enabled(dev):
            out["device_pool"] = int(wp.get_mempool_used_mem_current(dev))
        return out


def assemble(scene, grains, device, *, model=None, grid=None, history=None, clock=None, friction=(None, None),
             exact=None, projectiles=None, check_overlaps=False, needs=None) -> Simulation:
    """The one assembly of a :class:`Simulation`: model, state, contacts, solver, in that order.

    Args:
        scene: the validated scene; grains: its :class:`~demwarp.grainset.GrainSet` (host, stable-id order);
        device: a Warp device name (None: the scene's ``device``).
        model: the model to keep (a trim keeps its time step and skin); None builds it from the scene and grains.
        grid: the contacts' :class:`Grid`; None: the scene's domain box.
        history: a :class:`History` to install; None: the list is built fresh at the first step.
        clock: a :class:`~demwarp.core.solver.Clock` to start from (step, time origin, ...); None: step 0.
        friction: the (μ, μ_r) overrides in force (None: the scene's).
        exact: an :class:`ExactState` that replaces the state's arrays (a resume: bit for bit).
        projectiles: (Projectiles, sample_every) to put in the scene.
        check_overlaps: refuse initial overlaps beyond :data:`INITIAL_OVERLAP_LIMIT` (bad input: ConfigError).
        needs: what the run's stages add to a model built here (:class:`demwarp.core.model.StageNeeds`; None: nothing).
    """
    from .contacts import Contacts
    from .model import StageNeeds, build_model
    from .solver import Solver
    from .state import State

    dev = resolve_device(device or scene.device)
    model = model if model is not None else build_model(scene, grains, needs=needs or StageNeeds())
    density = [scene.materials[k].density for k in model.material_names]
    state = State(grains, model, density, dev)
    if exact is not None:
        state.load_exact(exact.arrays, exact.memory_order)
    if grid is None:
        origin, extent = domain_box(scene, grains, model)
        grid = Grid(origin=origin, extent=extent)
    contacts = Contacts(model, state, dev, origin=grid.origin, extent=grid.extent, dims=grid.dims)
    pj, every = projectiles if projectiles is not None else (None, 1)
    if history is not None:
        contacts.load_history(state, history.rows, overlapping_only=model.keep_separated,
                              x_at_build=history.x_at_build, rebuilds=history.rebuilds, projectiles=pj)
    solver = Solver(model, state, contacts, dev, reorder_every=scene.solver.reorder_every,
                    block_steps=scene.solver.block_steps, clock=clock, friction=friction, projectiles=pj,
                    sample_every=every)
    sim = Simulation(scene, dev, grains, model, state, contacts, solver, resolved=_resolved(scene, model, solver,
                                                                                            dev))
    if check_overlaps:
        check_initial_overlaps(sim)
    log.info("%d grains on %s; %s; time step %.3g s (%.3f of the Rayleigh time)", grains.count, dev, model.variant,
             model.time_step, model.time_step / model.rayleigh_time)
    return sim


def _resolved(scene, model, solver, device) -> dict:
    """The scene with the values the model, the solver and the device chose for ``auto`` and null settings."""
    from ..config import scene_to_dict

    contacts = solver.contacts
    return scene_to_dict(scene, time_step_seconds=model.time_step, skin=model.skin, device=device,
                         pair_list="half" if contacts.half else "full", slot_layout=contacts.layout,
                         body_contacts="apart" if solver.bodies_apart else "inline")


def domain_box(scene, grains, model):
    """Origin and extent [m] of the region the grains live in (the container, else their bounding box)."""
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

    The survivors keep their order (their ranks index the new arrays; their ids, :attr:`GrainSet.ids`, stay),
    velocities, spins and every contact and wall
    history with other survivors; the model (time step, skin, tables), the grid, the clock and the friction in
    force stay the same. Forces are evaluated anew at the next advance (without updating histories), as after
    LIGGGHTS' ``delete_atoms``.
    """
    from ..grainset import GrainSet
    from .history_rows import drop_grains
    from .solver import Clock

    keep = ~np.asarray(remove, dtype=bool)
    old = sim.solver
    h = sim.state.to_host(("x", "v", "w", "inv_mass"))
    glued = (h["inv_mass"] == 0)[keep]  # (a glued grain stays glued: demwarp.core.glue)
    # radii and materials from the host set (full precision), motion from the device
    grains = GrainSet(position=h["x"][keep], radius=np.asarray(sim.grains.radius)[keep],
                      material=np.asarray(sim.grains.material)[keep].astype(np.int32),
                      velocity=h["v"][keep], angular_velocity=h["w"][keep], ids=sim.grains.ids[keep],
                      marked=None if sim.grains.marked is None else sim.grains.marked[keep])
    rows = drop_grains(sim.contacts.history_rows(sim.state), keep)
    clock = Clock(step=old.step_count, time_origin=old.time_origin)
    new = assemble(sim.scene, grains, sim.device, model=sim.model,
                   grid=Grid(origin=sim.contacts.origin, dims=tuple(sim.contacts.dims)), history=History(rows),
                   clock=clock, friction=old.control.overrides)
    if glued.any():
        new.solver.glue(glued)
    return new


def check_initial_overlaps(sim, limit=INITIAL_OVERLAP_LIMIT):
    """Refuse a bed whose grains overlap each other (or a wall) by more than ``limit`` of the smaller radius at the
    start: such overlaps hold elastic energy that would blow the bed apart. The largest overlap is measured on the
    device; only when it is too large are the worst pair and the count found on the host (for the message).
    demwarp does not push overlapping grains apart: the input has to be fixed."""
    from ..errors import InstabilityError

    s = sim.solver
    try:
        s.setup()
        ratio = float(s.max_overlap.numpy()[0])
    except InstabilityError:  # an overlap beyond solver.max_overlap_ratio already
        ratio = float("inf")
    s.invalidate_forces()  # the run's own first stage sets up again (with its friction)
    if ratio <= limit:
        return
    from .input_checks import pair_overlaps

    x, r = sim.grains.position, sim.grains.radius
    pairs, ov = pair_overlaps(x, r)
    where = sim.scene.line_of("grains")
    if len(pairs):
        bad = ov > limit
        if bad.any():
            k = int(np.argmax(ov))
            raise ConfigError([(where, (f"{int(bad.sum())} pairs of initial grains overlap by more than {limit:g} of "
                                       f"the smaller radius (worst: grains {pairs[k, 0]} and {pairs[k, 1]}, "
                                       f"{ov[k]:.3g}); separate them in the input"))])
    from .input_checks import wall_overlap

    worst = wall_overlap(sim.scene.container, x, r)
    raise ConfigError([(where, (f"initial grains overlap the container's walls by up to {worst:.3g} of their radius "
                               f"(more than {limit:g}); move them inside"))])


def restore(scene, data, device, *, needs=None) -> Simulation:
    """A :class:`Simulation` in the exact state of a checkpoint's ``data``
    (:func:`demwarp.io.checkpoint.read_checkpoint`); ``needs``: what the run's stages add to the model
    (:class:`demwarp.core.model.StageNeeds`)."""
    import warp as wp

    from ..grainset import GrainSet
    from ..io.checkpoint import GRAIN_ARRAYS, projectile_arrays
    from .model import StageNeeds, build_model
    from .projectile import Projectiles
    from .solver import Clock
    from .state import compensated, scalar_type

    dev = resolve_device(device or scene.device)
    g, a = data["grains"], data["attrs"]
    grains = GrainSet(position=g["x"].astype(np.float64), radius=g["radius_host"],
                      material=g["material"].astype(np.int32), velocity=g["v"].astype(np.float64),
                      angular_velocity=g["w"].astype(np.float64), ids=g.get("ids"),
                      marked=g["marked"].astype(bool) if "marked" in g else None)
    model = build_model(scene, grains, radius_max=float(a["radius_max"]), needs=needs or StageNeeds())
    # exact values in the run's precision (the float64 GrainSet above only sizes the arrays; masses recomputed
    # from rounded radii would differ in the last bit), in the memory order of the run that wrote the checkpoint
    memory = g["memory_order"]
    exact = ExactState({name: g[name] for name in GRAIN_ARRAYS + ("x_lo",) if name in g}, memory)
    h, ha = data["contacts"], data["contacts_attrs"]
    projectiles = None
    if "projectiles" in data:
        q, scalar = data["projectiles"], scalar_type(model.precision)
        p = len(q["radius"])
        pj = Projectiles(q["x"], q["v"], q["w"], q["radius"], q["material"], np.zeros(p) + 1.0,
                         len(model.walls), scalar, dev, compensated=compensated(model.precision))
        for name in projectile_arrays(pj):
            dst = getattr(pj, name)
            if name in q:  # (x_at_build: the position itself in an older checkpoint)
                dst.assign(wp.array(q[name], dtype=dst.dtype, device=dev))
        h = {**h, "projectile_spring_t": q["spring_t"], "projectile_spring_r": q["spring_r"]}
        projectiles = (pj, int(data["projectiles_attrs"]["sample_every"]))
    clock = Clock(step=int(a["step"]), time_origin=float(a["time_origin"]),
                  rebuilds_at_reorder=int(ha["rebuilds_at_reorder"]), forces_valid=bool(a["forces_valid"]))
    # the same grid box as the run that wrote it: the reordering keys (and so the memory order) follow it
    sim = assemble(scene, grains, dev, model=model, grid=Grid(origin=ha["grid_origin"], dims=tuple(ha["grid_dims"])),
                   history=History(h, x_at_build=h["x_at_build"], rebuilds=int(ha["rebuilds"])), clock=clock,
                   exact=exact, projectiles=projectiles)
    if "walls" in data:  # (a checkpoint written before the walls could move has none: they stood still)
        sim.contacts.wall_state.from_host(data["walls"])
    return sim
