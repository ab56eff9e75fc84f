"""Runs a scene's stages on a :class:`demwarp.core.simulation.Simulation` and writes the output.

The :class:`Runner` advances the solver between sample points (observables every
``output.observables_every`` steps, grain snapshots every ``output.snapshot_every`` seconds),
shows one progress bar per stage and logs a periodic line. Stages ask it to advance; they never
call a kernel (docs/design.md §2).
"""

from __future__ import annotations

import logging
import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import analysis
from ..errors import InstabilityError
from ..io import schema
from ..io.h5md import WriterH5MD
from ..io.run_dir import ensure_room

log = logging.getLogger(__name__)

LOG_EVERY_SECONDS = 30.0
#: wall time [s] between rewrites of the XDMF sidecars while frames come (each rewrite lists every frame so far);
#: they are complete after every checkpoint, at the end and on any stop
SIDECAR_EVERY_SECONDS = 10.0


@dataclass
class StageRecord:
    """What one stage did: steps, simulated start and end [s], wall time [s]."""

    name: str
    steps: int
    t_start: float
    t_end: float
    wall_seconds: float
    info: dict = field(default_factory=dict)


class Interrupted(Exception):
    """Ctrl-C or SIGTERM arrived; a checkpoint was written at the end of the step block."""


class Runner:
    """Drives the solver for the stages and feeds the writer.

    It also owns the checkpoints: at the end of every stage, every ``output.checkpoint_every`` seconds
    of wall time, on an interruption (``request_stop()``, e.g. from a signal handler: honoured at the
    end of the current step block) and when the solver finds numerical trouble (the last good state).
    """

    def __init__(self, sim, out_dir, *, quiet=False, resume=None, run_id=""):
        self.sim = sim
        self.run_id = run_id
        self.solver = sim.solver
        self.out_dir = Path(out_dir)
        self.quiet = quiet
        self.records = []
        scene = sim.scene
        self.observables_every = scene.output.observables_every
        dt = sim.model.time_step
        self.snapshot_steps = max(1, int(round(scene.output.snapshot_every / dt))) if scene.output.snapshot_every else 0
        self.scene_yaml = sim.scene_yaml
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.results = {}
        self.stage_index = 0
        self.stage_start_step = 0
        self.stop_requested = False
        self.checkpoint_every = scene.output.checkpoint_every
        self._last_checkpoint = _time.perf_counter()
        self._last_frame_step = None
        self._sidecar_due, self._sidecar_written = False, _time.perf_counter()
        self.vtk = None
        if scene.output.vtk:
            from ..io.paraview import WriterVTK, pyvista_available

            if pyvista_available():
                self.vtk = WriterVTK(self.out_dir, scene.container,
                                     resume_time=None if resume is None else float(resume["attrs"]["time"]))
            else:
                log.warning("output.vtk: pyvista is not installed here, so no VTK files are written")
        if resume is None:
            (self.out_dir / "scene.yaml").write_text(self.scene_yaml)
            import warp as wp

            self.writer = WriterH5MD(self.out_dir / "result.h5", self.scene_yaml, author=sim.scene.output.author,
                                     device_name=wp.get_device(sim.device).name, run_id=run_id)
            g = sim.grains
            self.writer.particles(schema.GRAINS, g.radius, g.material, g.ids, sim.model.material_names,
                                 frame_dtype=_frame_dtype(sim))
        else:
            a = resume["attrs"]
            self.writer = WriterH5MD.reopen(self.out_dir / "result.h5", int(a["step"]))
            if "results" in self.writer.file:
                self.results = dict(self.writer.file["results"].attrs)
            self.stage_index = int(a["stage_index"])
            self.stage_start_step = int(a["step"]) - int(a["stage_steps"])
            self._last_frame_step = int(a["step"])

    @property
    def checkpoint_path(self):
        return self.out_dir / "checkpoint.h5"

    def stage_steps_done(self) -> int:
        """Steps done so far in the current stage (including those before a resume)."""
        return self.solver.step_count - self.stage_start_step

    def stage_t_start(self) -> float:
        """Simulated time at which the current stage began [s]."""
        return self.solver.time_origin + self.stage_start_step * self.sim.model.time_step

    def begin_stage(self, index):
        self.stage_index = index
        self.stage_start_step = self.solver.step_count

    def checkpoint(self, *, stage_index=None, stage_steps=None):
        """Write ``checkpoint.h5`` (atomically) for the current state."""
        from ..io.checkpoint import write_checkpoint

        write_checkpoint(self.checkpoint_path, self.sim,
                         stage_index=self.stage_index if stage_index is None else stage_index,
                         stage_steps=self.stage_steps_done() if stage_steps is None else stage_steps,
                         scene_yaml=self.scene_yaml, run_id=self.run_id)
        self._last_checkpoint = _time.perf_counter()
        self.write_sidecars()

    def request_stop(self):
        """Ask the run to stop at the end of the current step block (checkpoint, then Interrupted)."""
        self.stop_requested = True

    # ---------------------------------------------------------------- sampling
    def sample(self):
        """Write the scalar observables of the current step."""
        o = self.solver.observables()
        w = self.writer
        ensure_room(self.out_dir, 4096.0, "the observables", file=self.out_dir / "result.h5")
        w.observable("kinetic_energy", o.step, o.time, o.kinetic_energy)
        w.observable("kinetic_energy_translational", o.step, o.time, o.kinetic_translational)
        w.observable("kinetic_energy_rotational", o.step, o.time, o.kinetic_rotational)
        w.observable("contacts", o.step, o.time, o.contacts)
        w.observable("max_overlap", o.step, o.time, o.max_overlap_ratio)
        w.flush()
        return o

    def write_projectile_samples(self):
        """Append the projectile samples the solver drained to ``/observables/projectile/*``."""
        samples = self.solver.take_samples()
        if not samples:
            return
        ensure_room(self.out_dir, 300.0 * len(samples), "the projectile's samples", file=self.out_dir / "result.h5")
        steps = [x[0] for x in samples]
        times = [x[1] for x in samples]
        data = np.stack([x[2] for x in samples])  # (S, P, 5, 3)
        self.writer.projectile_samples(steps, times, data[:, 0])
        self.writer.flush()

    def frame(self):
        """Write a grain snapshot of the current step (once per step)."""
        s = self.solver
        if self._last_frame_step == s.step_count:
            return
        h = self.sim.state.to_host(("x", "v", "w"))
        frame_bytes = (9 * np.dtype(_frame_dtype(self.sim)).itemsize + 4) * h["x"].shape[0]  # (+ θ, float32)
        ensure_room(self.out_dir, frame_bytes * (3 if self.vtk is not None else 1), "a grain frame",
                    file=self.out_dir / "result.h5")
        theta = analysis.granular_temperature(h["x"], h["v"], 8 * self.sim.model.radius_max)
        self.writer.frame(schema.GRAINS, s.step_count, s.time, h["x"], h["v"], h["w"], theta)
        self._last_frame_step = s.step_count
        self._sidecar_due = True
        if _time.perf_counter() - self._sidecar_written > SIDECAR_EVERY_SECONDS:
            self.write_sidecars()
        if self.vtk is not None:
            g, pj = self.sim.grains, s.projectiles
            body = None
            if pj.count:
                body = {"position": pj.positions(), "velocity": pj.v.numpy(), "angular_velocity": pj.w.numpy(),
                        "radius": pj.radius.numpy()}
            self.vtk.frame(s.time, h["x"], h["v"], h["w"], g.radius, g.material, g.ids, projectile=body,
                           fields={"granular_temperature": theta})

    def write_sidecars(self):
        """Rewrite ``result.xdmf`` and ``result.xdmf2`` (every frame so far) if a frame came since the last time."""
        if self._sidecar_due and self.writer.file.id.valid:
            from ..io.paraview import write_xdmf

            write_xdmf(self.writer.file, self.out_dir / "result.xdmf")
            self._sidecar_due, self._sidecar_written = False, _time.perf_counter()

    def start(self):
        """Set up the forces (if not yet) and write the initial sample and frame."""
        if not self.solver.forces_valid:
            self.solver.setup()
        self.sample()
        self.frame()

    # ---------------------------------------------------------------- advancing
    def advance(self, steps: int, label: str, *, stop=None, check_steps=0):
        """Advance ``steps`` steps, sampling on schedule, with a progress bar for ``label``.

        With ``stop`` (a callable of the solver's :class:`Observables`), the stage ends early when it
        returns True; it is asked every ``check_steps`` steps. Returns the wall time [s].
        """
        from tqdm.auto import tqdm

        s = self.solver
        end = s.step_count + int(steps)
        t_wall0 = _time.perf_counter()
        next_log = t_wall0 + LOG_EVERY_SECONDS
        bar = tqdm(total=int(steps), desc=label, unit="step", disable=True if self.quiet else None, leave=False,
                   mininterval=0.5)
        try:
            while s.step_count < end:
                k = end - s.step_count
                k = min(k, self.observables_every - s.step_count % self.observables_every)
                if self.snapshot_steps:
                    k = min(k, self.snapshot_steps - s.step_count % self.snapshot_steps)
                if stop is not None and check_steps:
                    k = min(k, check_steps - s.step_count % check_steps)
                try:
                    s.advance(k)
                except InstabilityError:
                    self.checkpoint()  # the last good state, restored by the solver
                    raise
                bar.update(k)
                self.write_projectile_samples()
                if s.step_count % self.observables_every == 0 or s.step_count == end:
                    o = self.sample()
                    now = _time.perf_counter()
                    if now >= next_log:
                        rate = (s.step_count - (end - steps)) / (now - t_wall0)
                        eta = (end - s.step_count) / rate if rate > 0 else math.inf
                        log.info("%s: t = %.6g s, %.0f steps/s, ETA %.0f s, kinetic energy %.4g J", label,
                                 s.time, rate, eta, o.kinetic_energy)
                        next_log = now + LOG_EVERY_SECONDS
                if self.snapshot_steps and s.step_count % self.snapshot_steps == 0:
                    self.frame()
                bar.set_postfix_str(f"t={s.time:.4g}s", refresh=False)
                if stop is not None and check_steps and s.step_count % check_steps == 0:
                    if stop(s.observables()):
                        break
                if self.stop_requested:
                    self.checkpoint()
                    raise Interrupted(str(self.out_dir))
                if self.checkpoint_every and _time.perf_counter() - self._last_checkpoint > self.checkpoint_every:
                    self.checkpoint()
        finally:
            bar.close()
        return _time.perf_counter() - t_wall0

    def replace_simulation(self, sim, group_before: str):
        """Continue on ``sim`` (fewer grains, e.g. after trim): the frames so far move to
        ``/particles/<group_before>`` and ``/particles/grains`` starts anew for the new bed."""
        self.frame()
        self.writer.rename_particles(schema.GRAINS, group_before)
        self.sim = sim
        self.solver = sim.solver
        g = sim.grains
        self.writer.particles(schema.GRAINS, g.radius, g.material, g.ids, sim.model.material_names,
                                 frame_dtype=_frame_dtype(sim))
        self._last_frame_step = None
        self.frame()

    def record(self, name, steps, t_start, wall, **info):
        """Record a finished stage and checkpoint at its end (the next stage starts from there)."""
        rec = StageRecord(name, steps, t_start, self.solver.time, wall, info)
        self.records.append(rec)
        self.writer.stage(name, t_start=t_start, t_end=rec.t_end, steps=steps, wall_seconds=wall, **info)
        self.checkpoint(stage_index=self.stage_index + 1, stage_steps=0)
        return rec

    def finish(self):
        """Write the last frame and close the file."""
        if self.writer.file.id.valid:
            self.frame()
            self.write_sidecars()
            self.writer.close()

    def close(self):
        self.write_sidecars()
        self.writer.close()


def _frame_dtype(sim):
    """The dtype of the grain frames in result.h5: the run's precision."""
    return np.float64 if sim.model.precision == "float64" else np.float32
