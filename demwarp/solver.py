"""The time-stepping loop: velocity Verlet with the Hertz-Mindlin forces (physics.md §6.2).

:class:`Solver` owns the kernel variant chosen for the model (DESIGN §4), the device copies of the
model's tables and the scratch buffers. It advances the state in step blocks and reads a small
error word once per block; on trouble it restores the state of the block's start (the last good
state) and raises :class:`demwarp.errors.InstabilityError` naming the cause and what to change.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import warp as wp

from demwarp.kernels.forces import ERROR_NONFINITE, ERROR_OVERLAP, make_grain_force_kernel
from demwarp.kernels.integrate import make_integrators
from demwarp.kernels.projectile import make_projectile_kernels
from demwarp.kernels.reduce import make_reductions
from demwarp.kernels.types import make_types

from .contacts import Contacts, permuted
from .projectile import Projectiles
from .errors import InstabilityError
from .state import PER_GRAIN, State

log = logging.getLogger(__name__)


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

    ``step()`` is one velocity-Verlet step in LIGGGHTS order: first kick and drift, neighbour
    check (rebuild when a grain moved more than skin/2), forces (pairs, walls, gravity), second kick.
    """

    def __init__(self, model, state: State, contacts: Contacts, device, *, reorder_every=20, block_steps=200,
                 keep_last_good=True):
        self.model = model
        self.state = state
        self.contacts = contacts
        self.device = device
        self.reorder_every = reorder_every
        self.block_steps = block_steps
        self.keep_last_good = keep_last_good
        s = state.scalar
        self.scalar = s
        self.vec3 = state.vec3
        self.dt = s(model.time_step)
        self.gravity = self.vec3(*model.gravity)
        self.force_kernel = make_grain_force_kernel(s, int(model.rolling_model), model.friction, bool(model.walls))
        self.projectiles = Projectiles.empty(s, device)
        self.projectile_kernels = None
        self.sample_every = 0
        self._samples = None
        self._sample_slot = 0
        self._sample_steps = []
        self.samples = []  # host copies: (step, time, (P, 5, 3) array), drained by the runner
        self.samples_written = []  # the last sample the runner wrote
        self.integrate_initial, self.integrate_final = make_integrators(s)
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
        self._raise_on_error(restore=None)

    def add_projectiles(self, projectiles: Projectiles, *, sample_every: int = 1):
        """Put projectiles in the scene (compiles the force-kernel variant with projectile contacts) and
        sample their trajectory every ``sample_every`` steps (0: never) into :attr:`samples`."""
        m = self.model
        self.projectiles = projectiles
        self.force_kernel = make_grain_force_kernel(self.scalar, int(m.rolling_model), m.friction, bool(m.walls),
                                                    True)
        self.projectile_kernels = make_projectile_kernels(self.scalar, int(m.rolling_model), m.friction)
        self.sample_every = sample_every
        if sample_every:
            slots = self.block_steps // sample_every + 2
            self._samples = wp.zeros((slots, projectiles.count, 5), dtype=self.vec3, device=self.device)
        self.forces_valid = False  # the projectile's forces are not known yet: a setup evaluation follows

    def step(self, *, measure=False):
        """One velocity-Verlet step (physics.md §6.2)."""
        st, c, pj = self.state, self.contacts, self.projectiles
        n = st.grain_count
        # 1. initial_integrate: kick and drift (grains, then projectiles)
        wp.launch(self.integrate_initial, dim=n, inputs=[st.f, st.t, st.inv_mass, st.inv_inertia, self.dt],
                  outputs=[st.x, st.v, st.w], device=self.device)
        if pj.count:
            wp.launch(self.integrate_initial, dim=pj.count, inputs=[pj.f, pj.t, pj.inv_mass, pj.inv_inertia, self.dt],
                      outputs=[pj.x, pj.v, pj.w], device=self.device)
        # 2. neighbour decision: rebuild when some grain moved more than skin/2
        c.check_displacement(st)
        wp.capture_if(c.flag, on_true=self._rebuild)
        # 3-5. pair forces, walls, projectile contacts, gravity (with the half-step velocities)
        self._forces(update_history=True, measure=measure)
        # 6. final_integrate: second kick
        wp.launch(self.integrate_final, dim=n, inputs=[st.f, st.t, st.inv_mass, st.inv_inertia, st.x, self.dt],
                  outputs=[st.v, st.w, self.error], device=self.device)
        if pj.count:
            wp.launch(self.integrate_final, dim=pj.count,
                      inputs=[pj.f, pj.t, pj.inv_mass, pj.inv_inertia, pj.x, self.dt],
                      outputs=[pj.v, pj.w, self.error], device=self.device)
        self.step_count += 1
        if pj.count and self.sample_every and self.step_count % self.sample_every == 0:
            self._record_sample()

    def _record_sample(self):
        pj = self.projectiles
        if self._sample_slot == self._samples.shape[0]:
            self.drain_samples()
        wp.launch(self.projectile_kernels[1], dim=pj.count,
                  inputs=[self._sample_slot, pj.x, pj.v, pj.w, pj.contact_f, pj.contact_t],
                  outputs=[self._samples], device=self.device)
        self._sample_steps.append(self.step_count)
        self._sample_slot += 1

    def drain_samples(self):
        """Copy the projectile samples recorded on the device to :attr:`samples` (one host read)."""
        if not self._sample_slot:
            return
        data = self._samples.numpy()[: self._sample_slot].astype(np.float64)
        dt = self.model.time_step
        for k, step in enumerate(self._sample_steps):
            self.samples.append((step, self.time_origin + step * dt, data[k]))
        self._sample_slot = 0
        self._sample_steps = []

    def advance(self, steps: int):
        """Advance ``steps`` steps in blocks of ``block_steps``, checking the error word after each block."""
        if not self.forces_valid:
            self.setup()
        left = int(steps)
        while left > 0:
            block = min(left, self.block_steps)
            restore = self._restore_point() if self.keep_last_good else None
            for k in range(block):
                self.step(measure=(k == block - 1))
            left -= block
            self._raise_on_error(restore=restore)
            self.drain_samples()

    def _forces(self, *, update_history: bool, measure: bool):
        st, c, m, pj = self.state, self.contacts, self.model, self.projectiles
        if measure:
            self.max_overlap.zero_()
            self.contact_count.zero_()
        if pj.count:
            pj.f.zero_()
            pj.t.zero_()
        wp.launch(
            self.force_kernel,
            dim=st.grain_count,
            inputs=[
                st.x, st.v, st.w, st.radius, st.mass, st.material,
                c.nbr_index, c.nbr_count, c.capacity,
                self.walls, self._bodies(), self.tables,
                self.gravity, self.dt, int(update_history), int(m.limit_force), int(m.tangential_damping),
                int(m.cap_total), int(m.keep_separated), self.scalar(m.max_overlap_ratio), int(measure),
            ],
            outputs=[c.spring_t, c.spring_r, c.wall_spring_t, c.wall_spring_r, pj.spring_t, pj.spring_r, pj.f, pj.t,
                     st.f, st.t, self.max_overlap, self.contact_count, self.error],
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
        c = self.contacts
        if self.reorder_every and c.rebuilds - self.rebuilds_at_reorder >= self.reorder_every:
            self.reorder(rebuild=False)
        c.rebuild(self.state, overlapping_only=self.model.keep_separated)

    def reorder(self, *, rebuild=True):
        """Sort the grains by cell so that neighbours sit near in memory; ids and histories move along."""
        st, c = self.state, self.contacts
        if st.grain_count == 0:
            return
        perm = c.reorder_permutation(st)
        for name in PER_GRAIN:
            setattr(st, name, permuted(getattr(st, name), perm))
        c.permute(perm)
        pj = self.projectiles
        if pj.count:
            pj.spring_t = permuted(pj.spring_t, perm, pj.count)
            pj.spring_r = permuted(pj.spring_r, perm, pj.count)
        self.rebuilds_at_reorder = c.rebuilds
        if rebuild:
            c.rebuild(st, overlapping_only=self.model.keep_separated)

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
        key = tuple(id(a) for a in (pj.x, pj.v, pj.w, pj.radius, pj.mass, pj.material))
        if key != self._bodies_key:
            b = self._bodies_struct = self.types.Bodies()
            b.x, b.v, b.w, b.radius, b.mass, b.material, b.count = (pj.x, pj.v, pj.w, pj.radius, pj.mass,
                                                                    pj.material, pj.count)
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

    def _restore_point(self):
        st, c = self.state, self.contacts
        arrays = {("state", name): wp.clone(getattr(st, name)) for name in PER_GRAIN}
        arrays.update({("contacts", name): wp.clone(a) for name, a in c.arrays().items()})
        arrays.update({("projectiles", name): wp.clone(a) for name, a in self.projectiles.arrays().items()})
        return {"arrays": arrays, "capacity": c.capacity, "step": self.step_count, "rebuilds": c.rebuilds}

    def _restore(self, point):
        st, c = self.state, self.contacts
        owners = {"state": st, "contacts": c, "projectiles": self.projectiles}
        for (owner, name), a in point["arrays"].items():
            setattr(owners[owner], name, a)
        self._sample_slot, self._sample_steps = 0, []  # samples past the restore point are void
        c.capacity = point["capacity"]
        self.step_count = point["step"]

    def _raise_on_error(self, restore):
        err = self.error.numpy().copy()  # (on the CPU .numpy() is a view: zero_() below would clear it)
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
