"""Shared fixtures: the Warp devices to test on, and factory fixtures for small systems (HOOMD's habit): a
validation scene (``scene``), a simulation of it (``build``), one collision measured step by step (``collide``), a
random polydisperse bed (``random_bed``) and a simulation of grains in a small box (``bed_simulation``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from demwarp.config import load_scene
from demwarp.core.simulation import Simulation, init_warp

ROOT = Path(__file__).resolve().parents[1]
VALIDATION = ROOT / "scenarios" / "validation"


def _devices():
    wp = init_warp()
    devices = ["cpu"]
    if wp.get_cuda_device_count() > 0:
        devices.append("cuda:0")
    return devices


DEVICES = _devices()


@pytest.fixture(params=DEVICES)
def device(request):
    """Every available Warp device: the CPU always, CUDA where present."""
    return request.param


def _scene(name, *overrides):
    """A validation scene of scenarios/validation/ with ``--set``-style overrides."""
    return load_scene(VALIDATION / name, overrides=list(overrides))


@dataclass
class Collision:
    """What one binary collision did, measured step by step (grain 0 against grain 1 or a wall)."""

    v_before: np.ndarray
    w_before: np.ndarray
    v_after: np.ndarray
    w_after: np.ndarray
    v_partner_after: np.ndarray | None
    w_partner_after: np.ndarray | None
    max_overlap: float
    max_force: float
    duration: float
    sim: Simulation


def _collide(sim: Simulation, normal, *, max_steps=200000, wall=False):
    """Advance until grain 0 has touched and left its partner (grain 1, or a plane with unit ``normal``).

    Overlap is measured geometrically each step; the force is F·n on grain 0 (gravity off).
    """
    st = sim.state
    s = sim.solver
    s.setup()
    n = np.asarray(normal, dtype=float)
    order = st.order()

    def overlap(x, r):
        i = order[0]
        if wall:
            return r[i] - float(np.dot(x[i], n))
        j = order[1]
        return r[i] + r[j] - float(np.linalg.norm(x[i] - x[j]))

    r = st.radius.numpy().astype(float)
    v0 = st.v.numpy()[order[0]].astype(float)
    w0 = st.w.numpy()[order[0]].astype(float)
    touched = False
    t_in = None
    dmax = fmax = 0.0
    for _ in range(max_steps):
        s.advance(1)
        order = st.order()
        x = st.x.numpy().astype(float)
        d = overlap(x, r)
        if d > 0:
            if not touched:
                touched, t_in = True, s.time
            dmax = max(dmax, d)
            fmax = max(fmax, abs(float(np.dot(st.f.numpy()[order[0]], n))))
        elif touched:
            t_out = s.time
            v = st.v.numpy().astype(float)
            w = st.w.numpy().astype(float)
            return Collision(v0, w0, v[order[0]], w[order[0]], None if wall else v[order[1]],
                             None if wall else w[order[1]], dmax, fmax, t_out - t_in, sim)
    raise AssertionError("the collision did not end within max_steps")


def _build(scene_obj, device):
    return Simulation.from_scene(scene_obj, device=device)


BED_SCENE = """
name: test-bed
precision: {precision}
gravity: [0.0, 0.0, {gravity}]
time_step: 2.0e-6
materials:
  sand:  {{youngs_modulus: 1.0e7, poisson_ratio: 0.3, density: 2600}}
  steel: {{youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}}
interactions:
  - {{between: [sand, sand],  restitution: 0.6, friction: {mu}, rolling_friction: {mu_r}}}
  - {{between: [sand, steel], restitution: 0.6, friction: {mu}, rolling_friction: {mu_r}}}
container: {container}
grains: {{file: grains.csv, material: sand}}
solver: {{reorder_every: {reorder_every}}}
stages:
  - run: {{steps: 100}}
"""


def _random_bed(n, *, d_min=0.6e-3, d_max=1.4e-3, spacing=1.02, speed=0.5, seed=0, origin=(0.0, 0.0, 0.0)):
    """n polydisperse grains on a jittered cubic lattice (no overlaps) with random velocities and spins."""
    from demwarp.core.grains import GrainSet

    rng = np.random.default_rng(seed)
    side = int(np.ceil(n ** (1 / 3)))
    a = spacing * d_max
    idx = np.array([(i, j, k) for k in range(side) for j in range(side) for i in range(side)][:n], dtype=float)
    r = 0.5 * rng.uniform(d_min, d_max, n)
    jitter = rng.uniform(-1, 1, (n, 3)) * (0.5 * a - r[:, None]) * 0.9
    x = (idx - (side - 1) / 2) * a + jitter + np.asarray(origin)
    x[:, 2] += (side / 2) * a + 0.5 * d_max  # (clear of a floor at z = 0)
    v = rng.normal(0, speed, (n, 3))
    w = rng.normal(0, speed / (0.5 * d_max), (n, 3))
    return GrainSet(x, r, np.zeros(n, dtype=np.int32), v, w)


def _bed_simulation(tmp_path, grains, device, *, precision="float64", gravity=-9.81, mu=0.5, mu_r=0.3,
                   container="{shape: box, size: [0.02, 0.02], material: steel}", reorder_every=0, extra=()):
    """A Simulation of ``grains`` (written to a CSV, read back by the scene) in a small box."""
    from demwarp.config import load_scene_text
    from demwarp.core.grains import write_grain_csv

    write_grain_csv(tmp_path / "grains.csv", grains, ("sand", "steel"))
    text = BED_SCENE.format(precision=precision, gravity=gravity, mu=mu, mu_r=mu_r, container=container,
                            reorder_every=reorder_every)
    sc = load_scene_text(text, overrides=list(extra), source=str(tmp_path / "scene.yaml"), base_dir=str(tmp_path))
    return Simulation.from_scene(sc, device=device)


@pytest.fixture
def scene():
    """Factory: a validation scene of scenarios/validation/ with ``--set``-style overrides: ``scene(name, *sets)``."""
    return _scene


@pytest.fixture
def build():
    """Factory: the Simulation of a scene on a device: ``build(scene, device)``."""
    return _build


@pytest.fixture
def collide():
    """Factory: run one binary collision to its end and measure it (see :class:`Collision`)."""
    return _collide


@pytest.fixture
def random_bed():
    """Factory: n polydisperse grains on a jittered lattice with random velocities and spins."""
    return _random_bed


@pytest.fixture
def bed_simulation():
    """Factory: a Simulation of grains (written to a CSV, read back by a scene) in a small box:
    ``bed_simulation(tmp_path, grains, device, precision=..., gravity=..., ...)``."""
    return _bed_simulation


PIPELINE_SCENE = """
name: readers-test
precision: mixed
seed: 5
time_step: {rayleigh_fraction: 0.1}
materials:
  sand:  {youngs_modulus: 5.0e6, poisson_ratio: 0.3, density: 2600}
  steel: {youngs_modulus: 2.0e10, poisson_ratio: 0.3, density: 7865}
  wall:  {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, sand],  restitution: 0.5, friction: 0.52, rolling_friction: 0.3}
  - {between: [sand, steel], restitution: 0.5, friction: 0.5,  rolling_friction: 0.05}
  - {between: [sand, wall],  restitution: 0.5, friction: 0.5,  rolling_friction: 0.05}
  - {between: [steel, wall], restitution: 0.5, friction: 0.5,  rolling_friction: 0.05}
container: {shape: cylinder, diameter: 0.02, material: wall}
grains:
  material: sand
  count: 400
  diameters: [0.0012, 0.0016, 0.0020]
  weights: [1, 2, 1]
stages:
  - settle: {friction: 0.2, max_time: 0.3, kinetic_energy_per_grain: 2.0e-9, check_every: 0.01}
  - trim: {}
  - relax: {time: 0.003}
  - impact:
      projectile: {material: steel, diameter: 0.005, drop_height: 0.02}
      duration: 0.01
output: {observables_every: 200, snapshot_every: 0.004, vtk: true, author: Test Author}
"""


@pytest.fixture(scope="session")
def pipeline_run(tmp_path_factory):
    """The folder of one small run of the whole pipeline (settle → trim → relax → impact, ~400 grains, CPU, VTK
    on): every output file a reader test opens."""
    from demwarp.scenario import main

    out = tmp_path_factory.mktemp("pipeline")
    (out / "scene.in.yaml").write_text(PIPELINE_SCENE)
    assert main([str(out / "scene.in.yaml"), "--quiet", "--device", "cpu", "--out", str(out / "run")]) == 0
    return out / "run"
