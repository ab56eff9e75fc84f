"""Checkpoints: the full state *and* contact history, written atomically (docs/design.md §7).

``checkpoint.h5`` holds, in stable-id order and in the run's own precision: positions, velocities,
spins, the forces and torques of the last evaluation (so that a resumed run continues the
velocity-Verlet step exactly), radii and materials; every pair's springs keyed by the partners'
stable ids; each (grain, wall) and (grain, projectile) contact's springs, and the projectiles' positions at the
last neighbour build; the walls' state (where each is, its velocity, whether removed); the step count, the time origin, the stage being run and the steps
done in it; the grains file's glued marks, if it had them; the resolved scene and the versions. It is written to a temporary file and renamed,
so a crash never leaves half a checkpoint. Running N steps straight equals N/2 + checkpoint + N/2,
bit for bit on the CPU.
"""

from __future__ import annotations

import os
from pathlib import Path

import h5py
import numpy as np

from ..errors import ConfigError
from ..version import __version__

FORMAT = 1
#: per-grain arrays stored exactly (everything of State but the stable id, which is the row)
GRAIN_ARRAYS = ("x", "v", "w", "f", "t", "radius", "mass", "inv_mass", "inv_inertia", "material")
#: a projectile's arrays stored exactly (but its springs with the grains, stored in stable-id order; ``x_at_build``,
#: its position at the last build, is absent from checkpoints written before it was listed in the grains' rows)
PROJECTILE_ARRAYS = ("x", "v", "w", "f", "t", "contact_f", "contact_t", "radius", "mass", "inv_mass", "inv_inertia",
                     "material", "wall_spring_t", "wall_spring_r", "x_at_build")


def grain_arrays(state) -> tuple:
    """The grain arrays a checkpoint of ``state`` holds: :data:`GRAIN_ARRAYS`, and ``x_lo`` in the mixed
    precision (the positions' residuals: without them a resume would round every position to float32)."""
    return GRAIN_ARRAYS + (("x_lo",) if state.x_lo is not None else ())


def projectile_arrays(projectiles) -> tuple:
    """:data:`PROJECTILE_ARRAYS`, and ``x_lo`` with compensated positions."""
    return PROJECTILE_ARRAYS + (("x_lo",) if projectiles.x_lo is not None else ())


def result_run_id(path, where=None) -> str:
    """The run id of a result file (empty for one written before run ids); ConfigError at ``where`` (default: the
    path) when it cannot be read."""
    try:
        with h5py.File(path, "r") as f:
            return str(f["parameters"].attrs.get("run_id", "")) if "parameters" in f else ""
    except OSError as exc:
        raise ConfigError([(where or str(path), f"cannot read {path}: {exc}")]) from None


def write_checkpoint(path, sim, *, stage_index: int, stage_steps: int, scene_yaml: str, run_id: str = ""):
    """Write ``sim``'s state and history to ``path`` atomically (``path``.tmp, then rename). With no room for it, or
    when the write fails for lack of space, nothing is left but the last complete checkpoint (OutputError)."""
    from .run_dir import ensure_room, no_space

    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    ensure_room(path.parent, checkpoint_bytes(sim), "a checkpoint")
    try:
        _write(tmp, sim, stage_index=stage_index, stage_steps=stage_steps, scene_yaml=scene_yaml, run_id=run_id)
    except BaseException as exc:  # (a failed or interrupted write leaves no .tmp behind)
        tmp.unlink(missing_ok=True)
        if not isinstance(exc, OSError):
            raise
        if no_space(exc):
            from ..errors import OutputError

            raise OutputError(f"no space left writing a checkpoint in {path.parent}: free some space; the last "
                              f"complete checkpoint is kept") from None
        raise
    os.replace(tmp, path)


def checkpoint_bytes(sim) -> float:
    """About the bytes of a checkpoint of ``sim`` [B]: the grain arrays and the history rows (a full list)."""
    st, c = sim.state, sim.contacts
    scalar = 8 if sim.model.precision == "float64" else 4
    grains = sum(getattr(st, name).capacity for name in grain_arrays(st))
    rows = 2 * c.capacity * st.grain_count * (4 + 2 * 3 * scalar)  # (a half list is written as a full one)
    return float(grains + rows + c.x_at_build.capacity)


def _write(tmp, sim, *, stage_index, stage_steps, scene_yaml, run_id):
    import warp

    st, c, s = sim.state, sim.contacts, sim.solver
    order = st.order()
    with h5py.File(tmp, "w") as f:
        f.attrs["format"] = FORMAT
        f.attrs["demwarp_version"] = __version__
        f.attrs["warp_version"] = warp.config.version
        f.attrs["scene_yaml"] = scene_yaml
        f.attrs["run_id"] = run_id
        f.attrs["step"] = s.step_count
        f.attrs["time_origin"] = s.time_origin
        f.attrs["time"] = s.time
        f.attrs["stage_index"] = stage_index
        f.attrs["stage_steps"] = stage_steps
        f.attrs["forces_valid"] = bool(s.forces_valid)
        f.attrs["precision"] = sim.model.precision
        f.attrs["radius_max"] = sim.model.radius_max
        g = f.create_group("grains")
        for name in grain_arrays(st):
            g.create_dataset(name, data=getattr(st, name).numpy()[order])
        # the memory order (stable id at each index): a resume restores it, so that every sum whose order
        # follows memory (the projectile's reaction) and the reordering schedule stay the same
        g.create_dataset("memory_order", data=st.grain_id.numpy())
        # the host radii at full precision: the model (largest radius, bins of the analysis) is rebuilt from them
        g.create_dataset("radius_host", data=np.asarray(sim.grains.radius, dtype=np.float64))
        g.create_dataset("ids", data=sim.grains.ids)  # the grains' ids (a trim removes some and renumbers none)
        if sim.grains.marked is not None:  # the grains file's glued column (a later glue: {marked: true} reads it)
            g.create_dataset("marked", data=np.asarray(sim.grains.marked, dtype=np.uint8))
        h = f.create_group("contacts")
        h.attrs["capacity"] = c.capacity
        h.attrs["rebuilds"] = c.rebuilds
        h.attrs["grid_origin"] = c.origin
        h.attrs["grid_dims"] = np.asarray(c.dims)
        h.attrs["rebuilds_at_reorder"] = s.rebuilds_at_reorder
        rows = c.history_rows(st)
        projectile_springs = {name: rows.pop("projectile_" + name) for name in ("spring_t", "spring_r")}
        for name, value in rows.items():
            h.create_dataset(name, data=value)
        h.create_dataset("x_at_build", data=c.x_at_build.numpy()[order])
        pj = s.projectiles
        if pj.count:
            q = f.create_group("projectiles")
            q.attrs["sample_every"] = s.sampler.every
            for name in projectile_arrays(pj):
                q.create_dataset(name, data=getattr(pj, name).numpy())
            for name, value in projectile_springs.items():  # ((N, P, 3), stable-id order)
                q.create_dataset(name, data=value)
        walls = c.wall_state.to_host()  # (where the walls are, moving or removed: a resumed lift goes on exactly)
        if len(walls["kind"]):
            w = f.create_group("walls")
            for name, value in walls.items():
                w.create_dataset(name, data=value)


def read_checkpoint(path, where=None):
    """The checkpoint's contents as a dict of numpy arrays and attributes; ConfigError at ``where`` (default: the
    path) for a file that is missing, of another format or damaged."""
    path = Path(path)
    where = where or str(path)
    if not path.is_file():
        raise ConfigError([(where, f"no checkpoint at {path}")])
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != FORMAT:
                raise ConfigError([(where, f"{path} is not a demwarp checkpoint of format {FORMAT}")])
            data = {"attrs": dict(f.attrs)}
            for group in ("grains", "contacts", "projectiles", "walls"):
                if group in f:
                    data[group] = {k: f[group][k][...] for k in f[group]}
                    data[group + "_attrs"] = dict(f[group].attrs)
    except (OSError, KeyError, ValueError) as exc:
        raise ConfigError([(where, f"cannot read {path}: {str(exc)[:160]}")]) from None
    missing = [k for k in ("scene_yaml", "step", "time_origin", "stage_index", "stage_steps", "radius_max")
               if k not in data["attrs"]] + [g for g in ("grains", "contacts") if g not in data]
    if missing:
        raise ConfigError([(where, f"{path} is damaged: {', '.join(missing)} missing")])
    return data


def checkpoint_scene(data, source):
    """The resolved scene stored in a checkpoint (time step in s and skin in m fixed, so a trim that
    removed the smallest or largest grains does not change them on resume)."""
    from ..config import load_scene_text

    return load_scene_text(str(data["attrs"]["scene_yaml"]), source=f"{source} (checkpoint scene)",
                           base_dir=str(Path(source).parent))
