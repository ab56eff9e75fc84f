"""Checkpoints: the full state *and* contact history, written atomically (DESIGN §7).

``checkpoint.h5`` holds, in stable-id order and in the run's own precision: positions, velocities,
spins, the forces and torques of the last evaluation (so that a resumed run continues the
velocity-Verlet step exactly), radii and materials; every pair's springs keyed by the partners'
stable ids; the wall springs; the step count, the time origin, the stage being run and the steps
done in it; the resolved scene and the versions. It is written to a temporary file and renamed,
so a crash never leaves half a checkpoint. Running N steps straight equals N/2 + checkpoint + N/2,
bit for bit on the CPU.
"""

from __future__ import annotations

import os
from pathlib import Path

import h5py
import numpy as np

import demwarp

from .errors import ConfigError

FORMAT = 1
#: per-grain arrays stored exactly (everything of State but the stable id, which is the row)
GRAIN_ARRAYS = ("x", "v", "w", "f", "t", "radius", "mass", "inv_mass", "inv_inertia", "material")


def write_checkpoint(path, sim, *, stage_index: int, stage_steps: int, scene_yaml: str):
    """Write ``sim``'s state and history to ``path`` atomically (``path``.tmp, then rename)."""
    import warp

    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    st, c, s = sim.state, sim.contacts, sim.solver
    order = st.order()
    with h5py.File(tmp, "w") as f:
        f.attrs["format"] = FORMAT
        f.attrs["demwarp_version"] = demwarp.__version__
        f.attrs["warp_version"] = warp.config.version
        f.attrs["scene_yaml"] = scene_yaml
        f.attrs["step"] = s.step_count
        f.attrs["time_origin"] = s.time_origin
        f.attrs["time"] = s.time
        f.attrs["stage_index"] = stage_index
        f.attrs["stage_steps"] = stage_steps
        f.attrs["forces_valid"] = bool(s.forces_valid)
        f.attrs["precision"] = sim.model.precision
        f.attrs["radius_max"] = sim.model.radius_max
        g = f.create_group("grains")
        for name in GRAIN_ARRAYS:
            g.create_dataset(name, data=getattr(st, name).numpy()[order])
        # the host radii at full precision: the model (largest radius, bins of the analysis) is rebuilt from them
        g.create_dataset("radius_host", data=np.asarray(sim.grains.radius, dtype=np.float64))
        h = f.create_group("contacts")
        k = c.capacity
        h.attrs["capacity"] = k
        h.create_dataset("count", data=c.nbr_count.numpy()[order])
        h.create_dataset("partner", data=c.nbr_partner.numpy().reshape(-1, k)[order])
        h.create_dataset("spring_t", data=c.spring_t.numpy().reshape(-1, k, 3)[order])
        h.create_dataset("spring_r", data=c.spring_r.numpy().reshape(-1, k, 3)[order])
        w = c.wall_count
        h.create_dataset("wall_spring_t", data=c.wall_spring_t.numpy().reshape(-1, w, 3)[order] if w else
                         np.zeros((st.grain_count, 0, 3)))
        h.create_dataset("wall_spring_r", data=c.wall_spring_r.numpy().reshape(-1, w, 3)[order] if w else
                         np.zeros((st.grain_count, 0, 3)))
        pj = s.projectiles
        if pj.count:
            q = f.create_group("projectiles")
            q.attrs["sample_every"] = s.sample_every
            for name in ("x", "v", "w", "f", "t", "contact_f", "contact_t", "radius", "mass", "inv_mass",
                         "inv_inertia", "material", "wall_spring_t", "wall_spring_r"):
                q.create_dataset(name, data=getattr(pj, name).numpy())
            q.create_dataset("spring_t", data=pj.spring_t.numpy().reshape(-1, pj.count, 3)[order])
            q.create_dataset("spring_r", data=pj.spring_r.numpy().reshape(-1, pj.count, 3)[order])
    os.replace(tmp, path)


def read_checkpoint(path):
    """The checkpoint's contents as a dict of numpy arrays and attributes."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError([("--resume", f"no checkpoint at {path}")])
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != FORMAT:
                raise ConfigError([("--resume", f"{path} is not a demwarp checkpoint of format {FORMAT}")])
            data = {"attrs": dict(f.attrs)}
            for group in ("grains", "contacts", "projectiles"):
                if group in f:
                    data[group] = {k: f[group][k][...] for k in f[group]}
                    data[group + "_attrs"] = dict(f[group].attrs)
    except OSError as exc:
        raise ConfigError([("--resume", f"cannot read {path}: {exc}")]) from None
    return data


def checkpoint_scene(data, source):
    """The resolved scene stored in a checkpoint (time step in s and skin in m fixed, so a trim that
    removed the smallest or largest grains does not change them on resume)."""
    from .config import load_scene_text

    return load_scene_text(str(data["attrs"]["scene_yaml"]), source=f"{source} (checkpoint scene)",
                           base_dir=str(Path(source).parent))


def restore_simulation(scene, data, device):
    """A :class:`demwarp.simulation.Simulation` in the exact state of a checkpoint."""
    import warp as wp

    from .contacts import Contacts
    from .grains import GrainSet
    from .model import build_model
    from .simulation import Simulation, _domain_box, resolve_device
    from .solver import Solver
    from .state import State

    dev = resolve_device(device or scene.device)
    g = data["grains"]
    grains = GrainSet(position=g["x"].astype(np.float64), radius=g["radius_host"],
                      material=g["material"].astype(np.int32), velocity=g["v"].astype(np.float64),
                      angular_velocity=g["w"].astype(np.float64))
    model = build_model(scene, grains, radius_max=float(data["attrs"]["radius_max"]))
    density = [scene.materials[k].density for k in model.material_names]
    state = State(grains, model, density, dev)
    vec = state.vec3
    # exact values in the run's precision (the float64 GrainSet above only sized the arrays; masses
    # recomputed from rounded radii would differ in the last bit)
    for name in GRAIN_ARRAYS:
        dst = getattr(state, name)
        dst.assign(wp.array(g[name], dtype=dst.dtype, device=dev))
    origin, extent = _domain_box(scene, grains, model)
    contacts = Contacts(model, state, dev, origin=origin, extent=extent)
    h = data["contacts"]
    k = int(data["contacts_attrs"]["capacity"])
    contacts._allocate_rows(k)
    contacts.nbr_partner = wp.array(h["partner"].reshape(-1).astype(np.int32), dtype=wp.int32, device=dev)
    contacts.nbr_count = wp.array(h["count"].astype(np.int32), dtype=wp.int32, device=dev)
    contacts.spring_t = wp.array(h["spring_t"].reshape(-1, 3), dtype=vec, device=dev)
    contacts.spring_r = wp.array(h["spring_r"].reshape(-1, 3), dtype=vec, device=dev)
    if contacts.wall_count:
        contacts.wall_spring_t = wp.array(h["wall_spring_t"].reshape(-1, 3), dtype=vec, device=dev)
        contacts.wall_spring_r = wp.array(h["wall_spring_r"].reshape(-1, 3), dtype=vec, device=dev)
    contacts.rebuild(state, overlapping_only=model.keep_separated)
    solver = Solver(model, state, contacts, dev, reorder_every=scene.solver.reorder_every,
                    block_steps=scene.solver.block_steps)
    if "projectiles" in data:
        from .projectile import Projectiles

        q = data["projectiles"]
        p = len(q["radius"])
        pj = Projectiles(q["x"], q["v"], q["w"], q["radius"], q["material"], np.zeros(p) + 1.0, state.grain_count,
                         contacts.wall_count, state.scalar, dev)
        for name in ("x", "v", "w", "f", "t", "contact_f", "contact_t", "radius", "mass", "inv_mass", "inv_inertia",
                     "material", "wall_spring_t", "wall_spring_r"):
            dst = getattr(pj, name)
            dst.assign(wp.array(q[name], dtype=dst.dtype, device=dev))
        pj.spring_t = wp.array(q["spring_t"].reshape(-1, 3), dtype=vec, device=dev)
        pj.spring_r = wp.array(q["spring_r"].reshape(-1, 3), dtype=vec, device=dev)
        solver.add_projectiles(pj, sample_every=int(data["projectiles_attrs"]["sample_every"]))
    a = data["attrs"]
    solver.step_count = int(a["step"])
    solver.time_origin = float(a["time_origin"])
    solver.forces_valid = bool(a["forces_valid"])
    return Simulation(scene, dev, grains, model, state, contacts, solver)
