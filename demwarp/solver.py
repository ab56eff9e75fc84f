"""The time-stepping loop: velocity Verlet with the Hertz-Mindlin forces (physics.md §6.2).

:class:`Solver` owns the kernel variant chosen for the model (DESIGN §4), the device copies of the
model's tables and the scratch buffers. It advances the state in step blocks and reads a small
error word once per block; on trouble it restores the state of the block's start (the last good
state) and raises :class:`demwarp.errors.InstabilityError` naming the cause and what to change.
"""

from __future__ import annotations

import logging
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
import warp as wp

from demwarp.kernels.forces import make_grain_force_kernel
from demwarp.kernels.integrate import make_integrators
from demwarp.kernels.projectile import make_projectile_kernels
from demwarp.kernels.reduce import make_reductions
from demwarp.kernels.types import ERROR_CAPACITY, ERROR_NONFINITE, ERROR_OVERLAP, ERROR_SPEED, make_types

from .contacts import Contacts, permute_in_place
from .errors import InstabilityError
from .projectile import Projectiles
from .state import State

log = logging.getLogger(__name__)

#: captured step blocks kept per solver (each holds its launches' arguments; a few kB to MB on a GPU)
GRAPH_CACHE = 16


@dataclass
class Observables:
    """Scalars sampled on the host: kinetic energies [J], contacts (pairs + wall contacts) and max overlap
    δ/min(R) of the last step, max displacement since the last neighbour build [m], rebuilds so far."""

    step: int
    time: float
    kinetic_translational: float
    kinetic_rotational: float
    contacts: int
    max_overlap_ratio: float
    max_displacement: float
    rebuilds: int

    @property
    def kinetic_energy(self) -> float:
        return self.kinetic_translational + self.kinetic_rotational


class Solver:
    """Advances a :class:`State` and its :class:`Contacts` under a :class:`Model`.

    A step (``_launch_step``) is one velocity-Verlet step in LIGGGHTS order: first kick and drift, neighbour
    check (rebuild when a grain moved more than skin/2), forces (pairs, walls, gravity), second kick. Within a
    block of steps the second kick of a step, the first kick and drift of the next and its neighbour check run as
    one kernel (the same arithmetic, so the same result bit for bit as separate launches: one pass over the
    grains instead of three).
    """

    def __init__(self, model, state: State, contacts: Contacts, device, *, reorder_every=20, block_steps=200,
                 keep_last_good=True, graph=None):
        self.model = model
        self.state = state
        self.contacts = contacts
        self.reorder_every = reorder_every
        self.block_steps = block_steps
        self.keep_last_good = keep_last_good
        self.device = wp.get_device(device)
        #: run each step block as one captured graph (default: on every device; Warp replays graphs on the CPU
        #: too, without Python per launch)
        self.use_graph = True if graph is None else bool(graph)
        self._graphs = OrderedDict()  # block key -> captured graph, least recently used first
        self._shapes_seen = OrderedDict()  # block keys run once without a graph
        self._restore_buffers = {}
        self.block_log = []  # (steps, graph replayed?) of recent blocks, for tests and benchmarks
        self.grow_fill = 0.9  # rows grow before a block when the longest one fills more than this share
        self.reruns = 0  # blocks run again because a row outgrew its slots
        s = state.scalar
        self.scalar = s
        self.vec3 = state.vec3
        self.dt = s(model.time_step)
        self.max_speed_sq = s(model.max_speed**2)
        self.gravity = self.vec3(*model.gravity)
        self.force_kernel = make_grain_force_kernel(s, int(model.rolling_model), model.friction, bool(model.walls),
                                                    False, contacts.half, model.residual_contacts)
        self.projectiles = Projectiles.empty(s, device)
        self.projectile_kernels = None
        self.sample_every = 0
        self._samples = None
        self._sample_slot = 0
        self._sample_steps = []
        self.samples = []  # host copies: (step, time, (P, 5, 3) array), drained by the runner
        self.samples_written = []  # the last sample the runner wrote
        self.integrate_initial, self.integrate_final, self.integrate_between = make_integrators(s, state.compensated)
        self.reductions = make_reductions(s)
        np_s = np.float64 if s == wp.float64 else np.float32

        def table(a):
            return wp.array(np.asarray(a, dtype=np_s).reshape(-1), dtype=s, device=device)

        self._table = table
        self.types = make_types(s)
        t = self.tables = self.types.PairTables()
        t.e, t.g, t.beta = table(model.pair_e), table(model.pair_g), table(model.pair_beta)
        t.mu, t.mu_r = table(model.pair_mu), table(model.pair_mu_r)
        t.count = model.material_count
        self._scene_friction = (t.mu, t.mu_r)
        walls = model.walls
        w = self.walls = self.types.Walls()
        w.kind = wp.array(np.array([int(x.kind) for x in walls], dtype=np.int32), dtype=wp.int32, device=device)
        w.point = wp.array(np.array([x.point for x in walls], dtype=np_s).reshape(-1, 3), dtype=self.vec3,
                           device=device)
        w.axis = wp.array(np.array([x.axis for x in walls], dtype=np_s).reshape(-1, 3), dtype=self.vec3, device=device)
        w.radius = table([x.radius for x in walls])
        w.material = wp.array(np.array([x.material for x in walls], dtype=np.int32), dtype=wp.int32, device=device)
        w.count = len(walls)
        self._bodies_key = None
        self.error = wp.zeros(4, dtype=wp.int32, device=device)
        self.max_overlap = wp.zeros(1, dtype=s, device=device)
        self.contact_count = wp.zeros(1, dtype=wp.int32, device=device)
        self._energy = wp.zeros(2, dtype=wp.float64, device=device)
        self._displacement = wp.zeros(1, dtype=s, device=device)
        self.step_count = 0
        self.time_origin = 0.0
        self.forces_valid = False
        self.rebuilds_at_reorder = 0

    # ---------------------------------------------------------------- time
    @property
    def time(self) -> float:
        """Simulated time [s] (step count × Δt, plus the origin of a resumed run)."""
        return self.time_origin + self.step_count * self.model.time_step

    # ---------------------------------------------------------------- steps
    def setup(self):
        """Build the neighbour list and evaluate the forces once, with the full-step velocities and
        without updating any history (LIGGGHTS' `run` setup, physics.md §6.1)."""
        self.contacts.rebuild(self.state)
        self._forces(update_history=False, measure=True)
        self.forces_valid = True
        self._raise_on_error(self.error.numpy().copy(), restore=None)

    def add_projectiles(self, projectiles: Projectiles, *, sample_every: int = 1):
        """Put projectiles in the scene (compiles the force-kernel variant with projectile contacts) and
        sample their trajectory every ``sample_every`` steps (0: never) into :attr:`samples`."""
        m = self.model
        if self.state.compensated and projectiles.x_lo is None:  # (built without compensated=True: no residual yet)
            projectiles.x_lo = wp.zeros_like(projectiles.x)
        self.projectiles = projectiles
        self.force_kernel = make_grain_force_kernel(self.scalar, int(m.rolling_model), m.friction, bool(m.walls),
                                                    True, self.contacts.half, m.residual_contacts)
        self.projectile_kernels = make_projectile_kernels(self.scalar, int(m.rolling_model), m.friction,
                                                          self.state.compensated, m.residual_contacts)
        self.sample_every = sample_every
        if sample_every:
            slots = self.block_steps // sample_every + 2
            fields = 6 if self.state.compensated else 5  # (the position's residual last)
            self._samples = wp.zeros((slots, projectiles.count, fields), dtype=self.vec3, device=self.device)
        self.forces_valid = False  # the projectile's forces are not known yet: a setup evaluation follows

    def _launch_step(self, *, measure: bool, first: bool = True, last: bool = True):
        """The launches of one velocity-Verlet step (physics.md §6.2); no host read, so a graph can hold it.

        The grains' second kick of a step that is not the ``last`` of its block runs with their first kick,
        drift and neighbour check of the next step (``integrate_between``), so a step that is not the ``first``
        starts with those done. The projectiles are kicked apart (they are sampled between steps)."""
        st, c, pj = self.state, self.contacts, self.projectiles
        n = st.grain_count
        # 1. initial_integrate: kick and drift (grains, then projectiles)
        if first:
            wp.launch(self.integrate_initial, dim=n, inputs=[st.f, st.t, st.inv_mass, st.inv_inertia, self.dt],
                      outputs=[st.x, st.x_lo, st.v, st.w], device=self.device)
        if pj.count:
            wp.launch(self.integrate_initial, dim=pj.count, inputs=[pj.f, pj.t, pj.inv_mass, pj.inv_inertia, self.dt],
                      outputs=[pj.x, pj.x_lo, pj.v, pj.w], device=self.device)
        # 2. neighbour decision on the device: rebuild when some grain moved more than skin/2
        if first:
            c.check_displacement(st)
        wp.capture_if(c.flag, on_true=self._rebuild)
        # 3-5. pair forces, walls, projectile contacts, gravity (with the half-step velocities)
        self._forces(update_history=True, measure=measure)
        # 6. final_integrate: second kick (and for the grains, unless last, the next step's 1-2)
        if last:
            wp.launch(self.integrate_final, dim=n,
                      inputs=[st.f, st.t, st.inv_mass, st.inv_inertia, st.x, self.dt, self.max_speed_sq],
                      outputs=[st.v, st.w, self.error], device=self.device)
        else:
            c.flag.zero_()
            wp.launch(self.integrate_between, dim=n,
                      inputs=[st.f, st.t, st.inv_mass, st.inv_inertia, self.dt, self.max_speed_sq, c.x_at_build,
                              c.displacement_limit_sq],
                      outputs=[st.x, st.x_lo, st.v, st.w, self.error, c.flag], device=self.device)
        if pj.count:
            wp.launch(self.integrate_final, dim=pj.count,
                      inputs=[pj.f, pj.t, pj.inv_mass, pj.inv_inertia, pj.x, self.dt, self.max_speed_sq],
                      outputs=[pj.v, pj.w, self.error], device=self.device)

    def _sampled_steps(self, first: int, steps: int) -> list:
        """Steps in (first, first + steps] at which the projectiles are sampled."""
        every = self.sample_every if self.projectiles.count else 0
        if not every:
            return []
        return list(range((first // every + 1) * every, first + steps + 1, every))

    def _launch_block(self, first: int, steps: int):
        """The launches of ``steps`` steps from step ``first``; the last one measures contacts and overlap."""
        sampled = set(self._sampled_steps(first, steps))
        slot = self._sample_slot
        for k in range(steps):
            self._launch_step(measure=(k == steps - 1), first=(k == 0), last=(k == steps - 1))
            if first + k + 1 in sampled:
                self._record_sample(slot)
                slot += 1

    def _record_sample(self, slot: int):
        """Launch the recording of the projectiles' state into slot ``slot`` of the device sample buffer."""
        pj = self.projectiles
        wp.launch(self.projectile_kernels[1], dim=pj.count,
                  inputs=[slot, pj.x, pj.x_lo, pj.v, pj.w, pj.contact_f, pj.contact_t], outputs=[self._samples],
                  device=self.device)

    def _run_block(self, steps: int):
        """``steps`` steps: launched one by one, or as a graph captured once per block shape and memory layout
        (replays need no Python per launch and no host read per step). A shape is captured the second time it
        comes (blocks cut short by an output or a check come in many one-off lengths, and a capture costs more
        than launching the block once); the :data:`GRAPH_CACHE` most recently used graphs are kept."""
        first = self.step_count
        if self.projectiles.count and self.sample_every:
            self.drain_samples()  # the block's samples start at slot 0
        replayed = False
        graph = None
        if self.use_graph:
            self.contacts.refresh_buffers()  # (allocated here, never inside the capture)
            every = self.sample_every if self.projectiles.count else 0
            key = (steps, first % every if every else 0, self._layout_key())
            graph = self._graphs.get(key)
            if graph is not None:
                self._graphs.move_to_end(key)
                replayed = True
            elif key in self._shapes_seen:
                graph = self._capture(key, first, steps)
            else:
                self._shapes_seen[key] = None
                while len(self._shapes_seen) > 4 * GRAPH_CACHE:
                    self._shapes_seen.popitem(last=False)
        if graph is not None:
            try:
                wp.capture_launch(graph)
            except RuntimeError as exc:  # the driver would not instantiate it (nothing of it ran)
                log.warning("a captured block failed to launch on %s (%s): stepping without graphs", self.device, exc)
                self.use_graph = False
                self._graphs.clear()
                self._launch_block(first, steps)
        else:
            self._launch_block(first, steps)
        self._sample_steps += self._sampled_steps(first, steps)
        self._sample_slot = len(self._sample_steps)
        self.step_count = first + steps
        self.block_log = (self.block_log + [(steps, replayed)])[-64:]

    def _capture(self, key, first: int, steps: int):
        """Capture the launches of a block as a graph (not run: the caller launches it); None if capture fails."""
        self._load_modules()
        try:
            with wp.ScopedCapture(device=self.device, force_module_load=False) as capture:
                self._launch_block(first, steps)
        except Exception as exc:  # noqa: BLE001  (e.g. a driver without conditional graph nodes)
            log.warning("graph capture failed on %s (%s): stepping without graphs", self.device, exc)
            self.use_graph = False
            return None
        self._graphs[key] = capture.graph
        while len(self._graphs) > GRAPH_CACHE:  # layouts change (reordering keeps them, restores and growth do not)
            self._graphs.popitem(last=False)
        return capture.graph

    def _load_modules(self):
        """Load every kernel a block may launch before capturing it (a graph cannot load modules)."""
        kernels = [self.integrate_initial, self.integrate_final, self.integrate_between, self.force_kernel,
                   *vars(self.contacts.kernels).values()]
        if self.projectile_kernels:
            kernels += list(self.projectile_kernels)
        for kernel in kernels:
            kernel.module.load(self.device)

    def _layout_key(self) -> tuple:
        """What a captured block depends on: the address and length of every array it touches, and the capacity."""
        st, c, pj, t, w = self.state, self.contacts, self.projectiles, self.tables, self.walls
        arrays = [getattr(st, name) for name in st.per_grain] + list(c.arrays().values()) + list(pj.arrays().values())
        arrays += [c.flag, c._count_max, t.e, t.g, t.beta, t.mu, t.mu_r, w.kind, w.point, w.axis, w.radius,
                   w.material, pj.radius, pj.mass, pj.inv_mass, pj.inv_inertia, pj.material, self.error,
                   self.max_overlap, self.contact_count, self._samples]
        arrays += list(c._scratch.values())
        return (c.capacity, st.grain_count) + tuple((a.ptr, a.shape) for a in arrays if a is not None)

    def drain_samples(self):
        """Copy the projectile samples recorded on the device to :attr:`samples` (one host read)."""
        if not self._sample_slot:
            return
        data = self._samples.numpy()[: self._sample_slot].astype(np.float64)
        if data.shape[2] == 6:  # the whole position: x + x_lo
            data = data[:, :, :5].copy()
            data[:, :, 0] += self._samples.numpy()[: self._sample_slot, :, 5]
        dt = self.model.time_step
        for k, step in enumerate(self._sample_steps):
            self.samples.append((step, self.time_origin + step * dt, data[k]))
        self._sample_slot = 0
        self._sample_steps = []

    def advance(self, steps: int):
        """Advance ``steps`` steps in blocks of ``block_steps``, checking the error word after each block.

        A neighbour row that outgrew the list's capacity sends the block back to its start: the rows grow
        and the block runs again (the same steps, so the result does not depend on it).
        """
        if not self.forces_valid:
            self.setup()
        left = int(steps)
        while left > 0:
            block = min(left, self.block_steps)
            self._reorder_if_due()
            self._grow_if_nearly_full()
            restore = self._restore_point() if self.keep_last_good else None
            self.contacts.begin_block()
            self._run_block(block)
            err = self.error.numpy().copy()  # (on the CPU .numpy() is a view)
            if err[ERROR_CAPACITY] and not (err[ERROR_NONFINITE] or err[ERROR_OVERLAP] or err[ERROR_SPEED]) \
                    and restore is not None:
                self._grow_and_retry(restore)
                continue
            left -= block
            self._raise_on_error(err, restore=restore)
            self.drain_samples()

    def _grow_and_retry(self, restore):
        self.reruns += 1
        c = self.contacts
        largest = c.largest_row
        self._restore(restore)
        self.error.zero_()
        c.grow_to_fit(largest)
        log.info("neighbour rows grew to %d slots (a row of %d partners); the block runs again", c.capacity, largest)

    def _grow_if_nearly_full(self):
        """Widen the rows before a block when the last block's longest row filled more than :attr:`grow_fill` of
        them, so that a compacting bed rarely overflows them mid-block (an overflow reruns the whole block)."""
        c = self.contacts
        largest = c.largest_row
        if largest > self.grow_fill * c.capacity:
            c.grow_to_fit(largest)

    def _reorder_if_due(self):
        if self.reorder_every and self.contacts.rebuilds - self.rebuilds_at_reorder >= self.reorder_every:
            self.reorder()

    def _forces(self, *, update_history: bool, measure: bool):
        st, c, m, pj = self.state, self.contacts, self.model, self.projectiles
        if measure:
            self.max_overlap.zero_()
            self.contact_count.zero_()
        if pj.count:
            pj.f.zero_()
            pj.t.zero_()
        if c.half:  # (the scatter loop adds every pair's reaction to the partner's force)
            st.f.zero_()
            st.t.zero_()
        wp.launch(
            self.force_kernel,
            dim=st.grain_count,
            inputs=[
                st.x, st.x_lo if m.residual_contacts else None, st.v, st.w, st.radius, st.mass, st.material,
                c.nbr_index, c.nbr_count, *c.strides,
                self.walls, self._bodies(), self.tables,
                self.gravity, self.dt, int(update_history), int(m.limit_force), int(m.tangential_damping),
                int(m.cap_total), int(m.keep_separated), self.scalar(m.max_overlap_ratio), int(measure),
            ],
            outputs=[c.spring_t, c.spring_r, c.wall_spring_t, c.wall_spring_r, c.wall_held, pj.spring_t, pj.spring_r,
                     pj.f, pj.t, st.f, st.t, self.max_overlap, self.contact_count, self.error],
            device=self.device,
        )
        if pj.count:
            wp.launch(
                self.projectile_kernels[0],
                dim=pj.count,
                inputs=[self._bodies(), self.walls, self.tables, self.gravity, self.dt, int(update_history),
                        int(m.limit_force), int(m.tangential_damping), int(m.cap_total)],
                outputs=[pj.wall_spring_t, pj.wall_spring_r, pj.f, pj.t, pj.contact_f, pj.contact_t],
                device=self.device,
            )

    def _rebuild(self):
        self.contacts.refresh(self.state, self.error, overlapping_only=self.model.keep_separated)

    def reorder(self, *, rebuild=True):
        """Sort the grains by cell so that neighbours sit near in memory; ids and histories move along
        (in place: the arrays keep their memory, so captured blocks stay valid)."""
        st, c = self.state, self.contacts
        if st.grain_count == 0:
            return
        perm = c.reorder_permutation(st)
        through = c.reorder_buffers(self._idle_restore_buffer)
        for name in st.per_grain:
            permute_in_place(getattr(st, name), perm, 1, through)
        c.permute(perm, spare=self._idle_restore_buffer)
        pj = self.projectiles
        if pj.count:
            permute_in_place(pj.spring_t, perm, pj.count, through)
            permute_in_place(pj.spring_r, perm, pj.count, through)
        if rebuild:
            c.rebuild(st, overlapping_only=self.model.keep_separated)
        self.rebuilds_at_reorder = c.rebuilds

    def _idle_restore_buffer(self, dtype, length):
        """A restore-point buffer of ``dtype`` and ``length`` to use as scratch between blocks (its copy is void
        then: the next block takes a new restore point), or None."""
        for buffer in self._restore_buffers.values():
            if buffer.dtype == dtype and buffer.shape == (int(length),):
                return buffer
        return None

    def override_friction(self, friction=None, rolling_friction=None):
        """Replace μ and/or μ_r of every material pair (None keeps the scene's); ``restore_friction`` undoes it."""
        m = self.model
        mu = m.pair_mu if friction is None else np.full_like(m.pair_mu, friction)
        mu_r = m.pair_mu_r if rolling_friction is None else np.full_like(m.pair_mu_r, rolling_friction)
        self.tables.mu, self.tables.mu_r = self._table(mu), self._table(mu_r)

    def restore_friction(self):
        """Back to the scene's μ and μ_r."""
        self.tables.mu, self.tables.mu_r = self._scene_friction

    def _bodies(self):
        """The projectiles' struct, rebuilt only when their arrays were replaced (restore, resume)."""
        pj = self.projectiles
        key = tuple(id(a) for a in (pj.x, pj.x_lo, pj.v, pj.w, pj.radius, pj.mass, pj.material))
        if key != self._bodies_key:
            b = self._bodies_struct = self.types.Bodies()
            b.x, b.v, b.w, b.radius, b.mass, b.material, b.count = (pj.x, pj.v, pj.w, pj.radius, pj.mass,
                                                                    pj.material, pj.count)
            b.x_lo = pj.x_lo if pj.x_lo is not None else pj.x  # (read only with the residuals in the contacts)
            self._bodies_key = key
        return self._bodies_struct

    def force_rebuild(self):
        """Rebuild the neighbour list now (tests and callers that moved grains by hand)."""
        self.contacts.rebuild(self.state, overlapping_only=self.model.keep_separated)

    # ---------------------------------------------------------------- observables and errors
    def observables(self) -> Observables:
        """Sample the scalar observables (a few host reads). Contacts and overlap are those of the
        last step that measured them (the last step of every block)."""
        st = self.state
        self._energy.zero_()
        wp.launch(self.reductions.kinetic_energy, dim=st.grain_count,
                  inputs=[st.v, st.w, st.mass, st.inv_inertia], outputs=[self._energy], device=self.device)
        self._displacement.zero_()
        wp.launch(self.reductions.max_displacement, dim=st.grain_count, inputs=[st.x, self.contacts.x_at_build],
                  outputs=[self._displacement], device=self.device)
        e = self._energy.numpy()
        return Observables(step=self.step_count, time=self.time, kinetic_translational=float(e[0]),
                           kinetic_rotational=float(e[1]), contacts=int(self.contact_count.numpy()[0]),
                           max_overlap_ratio=float(self.max_overlap.numpy()[0]),
                           max_displacement=float(self._displacement.numpy()[0]), rebuilds=self.contacts.rebuilds)

    def _live_arrays(self) -> dict:
        """What a block changes: the moving state, the contact history, the projectiles (the grains' radius,
        mass, material and ids change only by a reordering, which happens between blocks)."""
        st, c, pj = self.state, self.contacts, self.projectiles
        arrays = {("state", name): getattr(st, name) for name in st.moving}
        arrays.update({("contacts", name): a for name, a in c.arrays().items()})
        arrays.update({("projectiles", name): a for name, a in pj.arrays().items()})
        return arrays

    def _restore_point(self):
        """Copies of the state, the contact history and the projectiles (into buffers reused block to block)."""
        buffers = {}
        for key, a in self._live_arrays().items():
            buffer = self._restore_buffers.get(key)
            if buffer is None or buffer.shape != a.shape or buffer.dtype != a.dtype:
                buffer = wp.empty_like(a)
            wp.copy(buffer, a)
            buffers[key] = buffer
        self._restore_buffers = buffers
        return {"arrays": buffers, "capacity": self.contacts.capacity, "step": self.step_count}

    def _restore(self, point):
        st, c = self.state, self.contacts
        owners = {"state": st, "contacts": c, "projectiles": self.projectiles}
        live = self._live_arrays()
        for key, buffer in point["arrays"].items():
            if live[key].shape == buffer.shape:
                wp.copy(live[key], buffer)
            else:  # the rows grew since the restore point: back to the old layout
                setattr(owners[key[0]], key[1], wp.clone(buffer))
        if c.capacity != point["capacity"]:
            c.capacity = point["capacity"]
            c._scratch.clear()
        self._sample_slot, self._sample_steps = 0, []  # samples past the restore point are void
        self.step_count = point["step"]

    def _raise_on_error(self, err, restore):
        if not err.any():
            return
        bad_step = self.step_count
        if restore is not None:
            self._restore(restore)
        self.error.zero_()
        kept = f"the state of step {self.step_count} (t = {self.time:.6g} s) was kept"
        if err[ERROR_NONFINITE]:
            raise InstabilityError(
                f"non-finite position or velocity by step {bad_step}: the integration blew up; {kept}; "
                f"reduce time_step (now {self.model.time_step:.3g} s, Rayleigh time {self.model.rayleigh_time:.3g} s)"
            )
        if err[ERROR_OVERLAP]:
            raise InstabilityError(
                f"an overlap above solver.max_overlap_ratio = {self.model.max_overlap_ratio:g} of a grain radius by "
                f"step {bad_step}; {kept}; reduce time_step (now {self.model.time_step:.3g} s) or check for "
                f"overlapping initial grains"
            )
        if err[ERROR_SPEED]:
            raise InstabilityError(
                f"a grain or projectile moved faster than solver.max_speed = {self.model.max_speed:g} m/s by step "
                f"{bad_step} (an explosion); {kept}; reduce time_step (now {self.model.time_step:.3g} s) or raise "
                f"solver.max_speed if such speeds are real"
            )
        if err[ERROR_CAPACITY]:
            raise InstabilityError(
                f"a neighbour row outgrew its {self.contacts.capacity} slots by step {bad_step} and no restore point "
                f"was kept to step again from; {kept}; run with keep_last_good on"
            )
