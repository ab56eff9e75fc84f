"""The time-stepping loop: velocity Verlet with the Hertz-Mindlin forces (docs/physics.md §6).

:class:`Solver` owns the kernel variants compiled for the model, the device copies of the model's tables and the
error word. It advances the state in step blocks and reads the error word once per block; on trouble it goes
back to the block's start (the last good state) and raises :class:`demwarp.errors.InstabilityError` naming the
cause and what to change. Its helpers: :class:`~demwarp.core.step_graphs.StepGraphs` (blocks as captured graphs),
:class:`~demwarp.core.restore.RestorePoints`, :class:`~demwarp.core.sampling.ProjectileSampler` and
:class:`~demwarp.core.control.Control` (the friction the stages may change).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import warp as wp

from demwarp.kernels.forces import make_force_kernels
from demwarp.kernels.integrate import make_integrators
from demwarp.kernels.projectile import make_projectile_kernels
from demwarp.kernels.reduce import make_reductions
from demwarp.kernels.types import (
    ERROR_CAPACITY,
    ERROR_NONFINITE,
    ERROR_OVERLAP,
    ERROR_SPEED,
    ContactSwitches,
    make_types,
)

from .control import Control
from .glue import glue_grains, release_grains
from .instability import diagnose, instability
from .kernel_args import KernelArgs
from .list_settings import bodies_apart
from .observables import Observables
from .projectile import Projectiles
from .restore import RestorePoints
from .sampling import ProjectileSampler
from .state import permute_in_place
from .step_graphs import StepGraphs

log = logging.getLogger(__name__)


@dataclass
class Clock:
    """Where a solver starts: ``step`` (steps done), ``time_origin`` [s] (the time of step 0), the rebuild count at
    the last reordering, and whether the state's forces are those of its positions (a resumed run's are)."""

    step: int = 0
    time_origin: float = 0.0
    rebuilds_at_reorder: int = 0
    forces_valid: bool = False


class Solver:
    """Advances a :class:`~demwarp.core.state.State` and its :class:`~demwarp.core.contacts.Contacts` under a model.

    A step (:meth:`_launch_step`) is one velocity-Verlet step in LIGGGHTS order (docs/physics.md §6.2). Within a
    block of steps the second kick of a step, the first kick and drift of the next and its neighbour check run as
    one kernel (the same arithmetic, so the same result bit for bit as separate launches: one pass over the grains
    instead of three).

    Attributes:
        keep_last_good: take a restore point before every block (needed to step again after a row overflow).
        grow_fill: rows grow before a block when the longest one fills more than this share of them.
        reruns: blocks run again because a row outgrew its slots.
    """

    def __init__(self, model, state, contacts, device, *, reorder_every: int, block_steps: int, keep_last_good=True,
                 graph=None, clock=None, friction=(None, None), projectiles=None, sample_every=1):
        """``reorder_every`` and ``block_steps``: the scene's ``solver`` keys; ``clock``: where to start (default step
        0, forces to evaluate); ``friction``: the (μ, μ_r) overrides in force (None: the scene's); ``projectiles``:
        the scene's projectiles, sampled every ``sample_every`` steps."""
        self.model, self.state, self.contacts = model, state, contacts
        self.device = wp.get_device(device)
        self.reorder_every, self.block_steps = reorder_every, block_steps
        self.keep_last_good = keep_last_good
        self.grow_fill = 0.9
        self.reruns = 0
        self.graphs = StepGraphs(self.device, enabled=True if graph is None else bool(graph))
        self.restore_points = RestorePoints()
        self.clock = Clock()
        s = self.scalar = state.scalar
        self.vec3 = state.vec3
        self.dt = s(model.time_step)
        self.max_speed_sq = s(model.max_speed**2)
        self.gravity = self.vec3(*model.gravity)
        self.types = make_types(s)
        integrators = make_integrators(s, state.compensated)
        self.integrate_initial = integrators.integrate_initial
        self.integrate_final = integrators.integrate_final
        self.integrate_between = integrators.integrate_between
        self.reductions = make_reductions(s)
        self.bodies_apart = bodies_apart(model.body_contacts, self.device)  # (solver.body_contacts on this device)
        self.force_kernels = self._force_kernels(projectiles=False)
        self.projectile_kernels = None
        self.projectiles = Projectiles.empty(s, device)
        self.sampler = ProjectileSampler(self.projectiles, None, every=0, block_steps=block_steps, compensated=False,
                                         device=device)
        np_s = np.float64 if s == wp.float64 else np.float32
        self._table = lambda a: wp.array(np.asarray(a, dtype=np_s).reshape(-1), dtype=s, device=device)
        self.control = Control(model, self._table)
        self.control.override_friction(*friction)
        self.tables = self._pair_tables()
        self.walls = self.contacts.walls
        self._switches = {update: self._contact_switches(update) for update in (False, True)}
        self.kernel_args = KernelArgs(self.types, s)
        self.error = wp.zeros(4, dtype=wp.int32, device=device)
        self.max_overlap = wp.zeros(1, dtype=s, device=device)
        self.contact_count = wp.zeros(1, dtype=wp.int32, device=device)
        self._energy = wp.zeros(2, dtype=wp.float64, device=device)
        self._displacement = wp.zeros(1, dtype=s, device=device)
        if projectiles is not None:
            self.add_projectiles(projectiles, sample_every=sample_every)
        if clock is not None:
            self.clock = clock

    # ---------------------------------------------------------------- setup
    def _force_kernels(self, *, projectiles: bool) -> tuple:
        m = self.model  # (the kernels a step launches in turn, with the same inputs: forces.make_force_kernels)
        return make_force_kernels(self.scalar, int(m.rolling_model), m.friction, bool(m.walls), projectiles,
                                  self.contacts.half, m.residual_contacts, self.bodies_apart)

    def _pair_tables(self):
        m, t = self.model, self.types.PairTables()
        t.e, t.g, t.beta = self._table(m.pair_e), self._table(m.pair_g), self._table(m.pair_beta)
        t.mu, t.mu_r = self.control.mu, self.control.mu_r
        t.count = m.material_count
        return t

    def _contact_switches(self, update_history: bool):
        """The contact law's runtime switches: the model's, with the history updated or not (the setup call)."""
        m, sw = self.model, ContactSwitches()
        sw.update_history, sw.limit_force, sw.tangential_damping = int(update_history), int(m.limit_force), int(
            m.tangential_damping)
        sw.cap_total, sw.resist_torsion = int(m.cap_total), int(m.resist_torsion)
        return sw

    def add_projectiles(self, projectiles: Projectiles, *, sample_every: int = 1):
        """Put projectiles in the scene (compiles the force-kernel variant with projectile contacts) and sample
        their trajectory every ``sample_every`` steps (0: never) into :attr:`samples`."""
        m = self.model
        if self.state.compensated and projectiles.x_lo is None:  # (built without compensated=True: no residual yet)
            projectiles.x_lo = wp.zeros_like(projectiles.x)
        self.projectiles = projectiles
        self.contacts.use_projectiles(projectiles)  # (the next build lists them: the setup's)
        self.force_kernels = self._force_kernels(projectiles=True)
        self.projectile_kernels = make_projectile_kernels(self.scalar, int(m.rolling_model), m.friction,
                                                          self.state.compensated, m.residual_contacts)
        self.sampler = ProjectileSampler(projectiles, self.projectile_kernels.record_sample, every=sample_every,
                                         block_steps=self.block_steps, compensated=self.state.compensated,
                                         device=self.device)
        self.clock.forces_valid = False  # the projectile's forces are not known yet: a setup evaluation follows

    @property
    def use_graph(self) -> bool:
        """Run step blocks as captured graphs (the default on every device)."""
        return self.graphs.enabled

    @use_graph.setter
    def use_graph(self, value: bool):
        self.graphs.enabled = bool(value)

    @property
    def block_log(self) -> list:
        """(steps, replayed?) of the recent blocks."""
        return self.graphs.log

    # ---------------------------------------------------------------- the clock
    @property
    def step_count(self) -> int:
        """Steps done."""
        return self.clock.step

    @property
    def time_origin(self) -> float:
        """Simulated time of step 0 [s] (a run resumed or trimmed keeps its origin)."""
        return self.clock.time_origin

    @property
    def time(self) -> float:
        """Simulated time [s] (step count × Δt, plus the origin)."""
        return self.clock.time_origin + self.clock.step * self.model.time_step

    @property
    def forces_valid(self) -> bool:
        """Whether the state's forces are those of its positions (else :meth:`setup` evaluates them first)."""
        return self.clock.forces_valid

    @property
    def rebuilds_at_reorder(self) -> int:
        return self.clock.rebuilds_at_reorder

    def invalidate_forces(self):
        """The next :meth:`advance` evaluates the forces first (e.g. after a check that evaluated them with other
        settings)."""
        self.clock.forces_valid = False

    # ---------------------------------------------------------------- steps
    def setup(self):
        """Build the neighbour list and evaluate the forces once, with the full-step velocities and without updating
        any history (as LIGGGHTS' `run` starts; docs/physics.md §6)."""
        self.contacts.rebuild(self.state, packed=self.restore_points.history)
        self._forces(update_history=False, measure=True)
        self.clock.forces_valid = True
        self._raise_on_error(self.error.numpy().copy(), restore=None)

    def advance(self, steps: int):
        """Advance ``steps`` steps in blocks of ``block_steps``, checking the error word after each block.

        A neighbour row that outgrew the list's capacity sends the block back to its start: the rows grow and the
        block runs again (the same steps, so the result does not depend on it).
        """
        if not self.clock.forces_valid:
            self.setup()
        left = int(steps)
        while left > 0:
            block = min(left, self.block_steps)
            self._reorder_if_due()
            self._grow_if_nearly_full()
            restore = self._restore_point() if self.keep_last_good else None
            self.contacts.lay_out_for_block(restore["history"] if restore else None, self.restore_points.history)
            self.contacts.begin_block()
            self._run_block(block)
            err = self.error.numpy().copy()  # (on the CPU .numpy() is a view)
            if err[ERROR_CAPACITY] and not (err[ERROR_NONFINITE] or err[ERROR_OVERLAP] or err[ERROR_SPEED]) \
                    and restore is not None:
                self._grow_and_retry(restore)
                continue
            left -= block
            self._raise_on_error(err, restore=restore)
            self.contacts.end_block()
            self.drain_samples()

    def _launch_step(self, *, measure: bool, first: bool = True, last: bool = True):
        """The launches of one velocity-Verlet step; no host read, so a graph can hold it.

        The grains' second kick of a step that is not the ``last`` of its block runs with their first kick, drift
        and neighbour check of the next step (``integrate_between``), so a step that is not the ``first`` starts
        with those done. The projectiles are kicked apart (they are sampled between steps)."""
        st, c, pj = self.state, self.contacts, self.projectiles
        n, dev = st.grain_count, self.device
        adds = int(c.half)  # the half list's force kernel adds into f, t: the kick that reads them zeroes them
        # 1-2. initial_integrate: kick and drift (grains, then projectiles), the neighbour decision on the device
        if first:
            c.flag.zero_()
            wp.launch(self.integrate_initial, dim=n,
                      inputs=[st.f, st.t, st.inv_mass, st.inv_inertia, self.dt, adds, c.x_at_build,
                              c.displacement_limit_sq],
                      outputs=[st.x, st.x_lo, st.v, st.w, c.flag], device=dev)
        if pj.count:
            wp.launch(self.integrate_initial, dim=pj.count,  # (a projectile's skin test, as a grain's)
                      inputs=[pj.f, pj.t, pj.inv_mass, pj.inv_inertia, self.dt, 1, pj.x_at_build,
                              c.displacement_limit_sq],
                      outputs=[pj.x, pj.x_lo, pj.v, pj.w, c.flag], device=dev)
        c.wall_state.launch(self.model.time_step, c.displacement_limit_sq, c.flag)  # (moving walls only)
        wp.capture_if(c.flag, on_true=self._rebuild)  # (the rebuild zeroes the flag)
        # 3-5. pair forces, walls, projectile contacts, gravity (with the half-step velocities)
        self._forces(update_history=True, measure=measure, zeroed=True)
        # 6. final_integrate: second kick (and for the grains, unless last, the next step's 1-2)
        if last:
            wp.launch(self.integrate_final, dim=n,
                      inputs=[st.f, st.t, st.inv_mass, st.inv_inertia, st.x, self.dt, self.max_speed_sq],
                      outputs=[st.v, st.w, self.error], device=dev)
        else:
            wp.launch(self.integrate_between, dim=n,
                      inputs=[st.f, st.t, st.inv_mass, st.inv_inertia, self.dt, self.max_speed_sq, c.x_at_build,
                              c.displacement_limit_sq, adds],
                      outputs=[st.x, st.x_lo, st.v, st.w, self.error, c.flag], device=dev)
        if pj.count:
            wp.launch(self.integrate_final, dim=pj.count,
                      inputs=[pj.f, pj.t, pj.inv_mass, pj.inv_inertia, pj.x, self.dt, self.max_speed_sq],
                      outputs=[pj.v, pj.w, self.error], device=dev)

    def _launch_block(self, first: int, steps: int):
        """The launches of ``steps`` steps from step ``first``; the last one measures contacts and overlap."""
        sampled = set(self.sampler.steps_in(first, steps))
        slot = self.sampler.next_slot
        for k in range(steps):
            self._launch_step(measure=(k == steps - 1), first=(k == 0), last=(k == steps - 1))
            if first + k + 1 in sampled:
                self.sampler.record(slot)
                slot += 1

    def _run_block(self, steps: int):
        """``steps`` steps, launched one by one or replayed as a graph (:class:`StepGraphs`)."""
        first = self.clock.step
        self.drain_samples()  # the block's samples start at slot 0
        if self.graphs.enabled:
            self.contacts.refresh_buffers()  # (allocated here, never inside a capture)
        every = self.sampler.every
        key = (steps, first % every if every else 0, self._layout_key())
        self.graphs.run(key, steps, lambda: self._launch_block(first, steps), self._load_modules)
        self.sampler.recorded(first, steps)
        self.clock.step = first + steps

    def _forces(self, *, update_history: bool, measure: bool, zeroed: bool = False):
        """The force evaluation; ``zeroed``: the kicks before it zeroed the forces the kernels add into (a step's
        launches), else they are zeroed here."""
        st, c, m, pj = self.state, self.contacts, self.model, self.projectiles
        switches = self._switches[bool(update_history)]
        if measure:
            self.max_overlap.zero_()
            self.contact_count.zero_()
        if not zeroed:
            if pj.count:
                pj.f.zero_()
                pj.t.zero_()
            if c.half:  # (the scatter loop adds every pair's reaction to the partner's force)
                st.f.zero_()
                st.t.zero_()
        a = self.kernel_args
        inputs = [a.grains(st, m.residual_contacts), a.rows(c), self.walls, a.bodies(pj), self.tables, self.gravity,
                  self.dt, switches, int(m.keep_separated), a.springs("springs", c.spring_t, c.spring_r),
                  a.loads("body_loads", pj.f, pj.t), a.loads("loads", st.f, st.t),
                  a.checks(measure, self.max_overlap, self.contact_count, self.error, m.max_overlap_ratio)]
        for kernel in self.force_kernels:
            wp.launch(kernel, dim=st.grain_count, inputs=inputs, device=self.device)
        if pj.count:
            wp.launch(self.projectile_kernels.walls_gravity, dim=pj.count,
                      inputs=[a.bodies(pj), self.walls, self.tables, self.gravity, self.dt, switches],
                      outputs=[a.springs("wall_springs", pj.wall_spring_t, pj.wall_spring_r), pj.f, pj.t,
                               pj.contact_f, pj.contact_t],
                      device=self.device)

    def evaluate_forces(self, *, update_history: bool = True, measure: bool = False):
        """One force evaluation as a step launches it (forces, torques, springs; no integration): for benchmarks."""
        self._forces(update_history=update_history, measure=measure)

    def _rebuild(self):
        """The rebuild a step's skin test asked for (under the conditional node), then the test's flag zeroed."""
        self.contacts.refresh(self.state, self.error, overlapping_only=self.model.keep_separated)
        self.contacts.flag.zero_()

    def _load_modules(self):
        """Load every kernel a block may launch before capturing it (a graph cannot load modules)."""
        kernels = [self.integrate_initial, self.integrate_final, self.integrate_between, *self.force_kernels,
                   *self.contacts.kernel_list()]
        if self.projectile_kernels:
            kernels += list(vars(self.projectile_kernels).values())
        for kernel in kernels:
            kernel.module.load(self.device)

    def _layout_key(self) -> tuple:
        """What a captured block depends on: the address and length of every array it touches, and the rows' width
        (compact rows: 0, their widths are data)."""
        st, c, pj, t = self.state, self.contacts, self.projectiles, self.tables
        arrays = [getattr(st, name) for name in st.per_grain] + c.layout_arrays() + list(pj.arrays().values())
        arrays += [t.e, t.g, t.beta, t.mu, t.mu_r, *c.wall_state.arrays(), pj.radius, pj.mass,
                   pj.inv_mass, pj.inv_inertia, pj.material, self.error, self.max_overlap, self.contact_count,
                   self.sampler.buffer]
        return (c.uniform_capacity, st.grain_count, c.wall_state.moving) + tuple(
            (a.ptr, a.shape) for a in arrays if a is not None)

    # ---------------------------------------------------------------- between blocks
    def _grow_and_retry(self, restore):
        self.reruns += 1
        c = self.contacts
        largest = c.largest_row
        self._restore(restore)  # (compact rows: the next block's lay-out widens the rows the builds cut)
        self.error.zero_()
        if not c.compact:
            c.grow_to_fit(largest, copy=restore["history"])
            log.info("neighbour rows grew to %d slots (a row of %d partners); the block runs again", c.capacity,
                     largest)
        else:
            log.info("a row outgrew its slots; compact rows now keep %d slots of slack; the block runs again",
                     c.widen_slack())

    def _grow_if_nearly_full(self):
        """Widen rows of one width before a block when the last block's longest row filled more than
        :attr:`grow_fill` of them, so that a compacting bed rarely overflows them mid-block (an overflow reruns the
        whole block). Compact rows get their slack back before every block instead (``lay_out_for_block``)."""
        c = self.contacts
        largest = 0 if c.compact else c.largest_row
        if largest > self.grow_fill * c.capacity:
            c.grow_to_fit(largest, packed=self.restore_points.history)

    def _reorder_if_due(self):
        if self.reorder_every and self.contacts.rebuilds - self.clock.rebuilds_at_reorder >= self.reorder_every:
            self.reorder()

    def reorder(self, *, rebuild=True):
        """Sort the grains by cell so that neighbours sit near in memory; ids and histories move along (in place:
        the arrays keep their memory, so captured blocks stay valid)."""
        st, c = self.state, self.contacts
        if st.grain_count == 0:
            return
        perm = c.reorder_permutation(st)
        spare = self.restore_points.idle_buffer
        through = c.reorder_buffers(spare)
        for name in st.per_grain:
            permute_in_place(getattr(st, name), perm, 1, through)
        c.permute(perm, spare=spare, packed=self.restore_points.history)
        if rebuild:
            c.rebuild(st, overlapping_only=self.model.keep_separated, packed=self.restore_points.history)
        self.clock.rebuilds_at_reorder = c.rebuilds

    def force_rebuild(self):
        """Rebuild the neighbour list now (tests and callers that moved grains by hand)."""
        self.contacts.rebuild(self.state, overlapping_only=self.model.keep_separated, packed=self.restore_points.history)

    # ---------------------------------------------------------------- the stages' controls
    def override_friction(self, friction=None, rolling_friction=None):
        """Replace μ and/or μ_r of every material pair (None keeps the scene's); :meth:`restore_friction` undoes it."""
        self.control.override_friction(friction, rolling_friction)
        self.tables.mu, self.tables.mu_r = self.control.mu, self.control.mu_r

    def restore_friction(self):
        """Back to the scene's μ and μ_r."""
        self.override_friction(None, None)

    def move_wall(self, name: str, velocity=None):
        """Move the container's wall ``name`` at ``velocity`` (3,) [m/s] from where it is (zero: stop it there; None:
        take it away, it touches nothing from now on)."""
        walls = self.contacts.wall_state
        walls.set_velocity(name, velocity) if velocity is not None else walls.remove(name)
        self.clock.forces_valid = False  # (the next advance starts as a LIGGGHTS `run` does: setup forces)

    def glue(self, selected) -> int:
        """Fix the grains ``selected`` ((N,) bool, stable-id order) where they are (:func:`.glue.glue_grains`)."""
        self.clock.forces_valid = False
        return glue_grains(self.state, selected)

    def release(self, selected, mass, inertia, velocity):
        """Let glued grains ``selected`` go at ``velocity`` [m/s] (:func:`.glue.release_grains`)."""
        release_grains(self.state, selected, mass, inertia, velocity)

    # ---------------------------------------------------------------- samples
    @property
    def samples(self) -> list:
        """The projectile samples on the host not yet taken: (step, time [s], (P, 5, 3) array)."""
        return self.sampler.samples

    def drain_samples(self):
        """Copy the projectile samples recorded on the device to :attr:`samples` (one host read)."""
        self.sampler.drain(self.clock.time_origin, self.model.time_step)

    def take_samples(self) -> list:
        """The samples so far, handed over (:attr:`samples` empties); :meth:`last_sample` keeps the last."""
        return self.sampler.take()

    def last_sample(self):
        """The last sample taken, (step, time [s], (P, 5, 3) array), or None."""
        return self.sampler.last()

    # ---------------------------------------------------------------- observables and errors
    def observables(self) -> Observables:
        """Sample the scalar observables (a few host reads). Contacts and overlap are those of the last step that
        measured them (the last step of every block)."""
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
        """What a block changes, less the contacts' rows (packed apart, the walls' and projectiles' slots with them):
        the moving state, the contacts' per-grain arrays, the projectiles (the grains' radius, mass, material and ids
        change only by a reordering, which happens between blocks)."""
        st, c, pj = self.state, self.contacts, self.projectiles
        arrays = {("state", name): getattr(st, name) for name in st.moving}
        arrays.update({("contacts", name): a for name, a in c.per_grain_arrays().items()})
        arrays.update({("projectiles", name): a for name, a in pj.arrays().items()})
        return arrays

    def _restore_point(self):
        """Copies of the state, the contact history (packed) and the projectiles (into buffers reused block to
        block)."""
        return self.restore_points.take(self._live_arrays(), self.contacts, step=self.clock.step)

    def _restore(self, point):
        RestorePoints.copy_back(point, self._live_arrays(), self.contacts)
        self.sampler.void()  # samples past the restore point are void
        self.clock.step = point["step"]

    def _raise_on_error(self, err, restore):
        if not err.any():
            return
        bad_step = self.clock.step
        found = diagnose(self)  # (the bad state, before going back to the good one)
        if restore is not None:
            self._restore(restore)
        self.error.zero_()
        raise instability(err, self.model, bad_step, f"the state of step {self.clock.step} (t = {self.time:.6g} s) "
                                                     f"was kept", self.contacts.capacity, found)

    def memory_arrays(self) -> dict:
        """The device arrays the solver holds beside the state and contacts, by owner (for the census)."""
        return {"projectiles": list(self.projectiles.arrays().values()), "restore_point": self.restore_points.arrays()}
