"""The lab protocols (issue 34): a wall that moves or is removed, a finite cylinder, glued grains, the heap stage.

Closed forms where there are: a wall moving into a resting grain throws it as a grain thrown at the still wall
rebounds, seen from the wall (Galilean invariance: the wall's velocity is in the contact's relative velocity); the
finite cylinder's distance on the device equals its host mirror. The heap stage runs a small lifted-cylinder heap;
a run stopped mid-lift resumes to the straight run bit for bit.
"""

import h5py
import numpy as np
import pytest
from test_checkpoint import _run_until

from demwarp.config import load_scene_text
from demwarp.errors import ConfigError
from demwarp.scenario import run_scene

#: the study's sand and steel walls at its Δt (the heap and pour scenes' materials)
SAND_ON_STEEL = """time_step: 8.0e-7
materials:
  sand: {youngs_modulus: 1.0e8, poisson_ratio: 0.3, density: 2600}
  wall: {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, sand], restitution: 0.6, friction: 0.52, rolling_friction: 0.3}
  - {between: [sand, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}
"""

WALL_HIT = """
name: moving-wall
precision: float64
gravity: [0.0, 0.0, 0.0]
time_step: 1.0e-7
materials:
  sand: {youngs_modulus: 1.0e8, poisson_ratio: 0.3, density: 2600}
  wall: {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}
container: {shape: floor, material: wall}
grains:
  material: sand
  inline:
    - {position: [0.0, 0.0, 0.00055], radius: 0.0005, velocity: [0.0, 0.0, VZ]}
stages:
  - STAGE
output: {observables_every: 100, vtk: false}
"""


def _last_velocity(path):
    with h5py.File(path / "result.h5") as f:
        return f["particles/grains/velocity/value"][-1, 0]


def test_a_moving_wall_throws_a_grain_as_a_still_wall_returns_one(tmp_path):
    """The floor moving up at 0.1 m/s into a grain at rest gives it 0.1 + e·0.1 m/s: what the still floor gives a
    grain that comes at 0.1 m/s, plus the wall's speed (the contact sees v_i − v_wall)."""
    still = load_scene_text(WALL_HIT.replace("VZ", "-0.1").replace("STAGE", "run: {time: 0.004}"))
    run_scene(still, out=tmp_path / "still", quiet=True, device="cpu")
    rebound = _last_velocity(tmp_path / "still")[2]
    assert 0.055 < rebound < 0.065  # (e = 0.6 at this Δt)
    moving = load_scene_text(WALL_HIT.replace("VZ", "0.0").replace(
        "STAGE", "move_wall: {wall: floor, velocity: [0, 0, 0.1], time: 0.004}"))
    run_scene(moving, out=tmp_path / "moving", quiet=True, device="cpu")
    v = _last_velocity(tmp_path / "moving")
    assert v[2] == pytest.approx(0.1 + rebound, rel=2e-3)
    assert abs(v[0]) < 1e-12 and abs(v[1]) < 1e-12


def test_the_finite_cylinder_on_the_device_is_its_host_mirror():
    """Distances to a cylinder of radius 5 mm between z = 0 and 10 mm, inside, outside and beyond its ends (the rim
    circle's nearest point there), from the kernel's wall_distance and from model.Wall.distance."""
    import warp as wp
    from demwarp.kernels.types import make_types
    from demwarp.kernels.walls import make_wall_geometry

    from demwarp.core.model import Wall, WallKind
    from demwarp.core.walls import DeviceWalls

    wp.init()
    types = make_types(wp.float64)
    wall = Wall(WallKind.CYLINDER, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.005, 0, "cylinder", (0.0, 0.01))
    walls = DeviceWalls([wall], types, wp.float64, wp.vec3d, "cpu")
    distance = make_wall_geometry(wp.float64, False)

    @wp.kernel
    def measure(walls: types.Walls, x: wp.array(dtype=wp.vec3d), d: wp.array(dtype=wp.float64)):
        i = wp.tid()
        di, _n = distance(walls, 0, x[i], x[i])
        d[i] = di

    rng = np.random.default_rng(4)
    pts = np.column_stack([rng.uniform(-0.009, 0.009, 400), rng.uniform(-0.009, 0.009, 400),
                           rng.uniform(-0.006, 0.016, 400)])
    x = wp.array(pts, dtype=wp.vec3d, device="cpu")
    d = wp.zeros(len(pts), dtype=wp.float64, device="cpu")
    wp.launch(measure, dim=len(pts), inputs=[walls.struct, x, d], device="cpu")
    assert np.allclose(d.numpy(), wall.distance(pts), rtol=0, atol=1e-15)
    below = np.array([[0.006, 0.0, -0.001]])  # 1 mm out and 1 mm below the rim: √2 mm from it
    assert wall.distance(below)[0] == pytest.approx(np.sqrt(2) * 1e-3)


HEAP = """
name: heap-test
precision: mixed
seed: 3
""" + SAND_ON_STEEL + """container: {shape: cylinder, diameter: 0.006, height: 0.02, material: wall}
grains:
  material: sand
  count: 150
  diameters: [0.0008, 0.0010, 0.0012]
solver: {skin: 0.0003}
stages:
  - settle: {max_time: 0.06, kinetic_energy_per_grain: 1.0e-9, check_every: 0.01}
  - glue: {below: 0.0006}
  - move_wall: {wall: cylinder, velocity: [0, 0, 0.2], time: 0.03, remove: true}
  - settle: {max_time: 0.05, energy: translational, check_every: 0.01}
  - heap: {sectors: 4, cell: 0.001}
output: {observables_every: 500, checkpoint_every: 0, vtk: false}
"""


def test_a_lifted_cylinder_leaves_a_heap_on_a_glued_base(tmp_path, monkeypatch):
    """Settle, glue the base, lift the cylinder (removed at the end), settle, measure: the glued grains never move,
    the grains spread beyond the cylinder, /results holds the heap's angle with its unit; stopped mid-lift and
    resumed, the run ends bit-identical to the straight one (the wall's motion is in the checkpoint)."""
    scene = load_scene_text(HEAP)
    run_scene(scene, out=tmp_path / "straight", quiet=True, device="cpu")
    with h5py.File(tmp_path / "straight" / "result.h5") as f:
        x, times = f["particles/grains/position/value"], f["particles/grains/position/time"][...]
        assert len(times) == 3  # (the first frame, the glue's, the last)
        first_after_glue, last = x[int(np.argmin(np.abs(times - f["stages/01_glue"].attrs["t_start"])))], x[-1]
        res = f["results"].attrs
        assert 0 < res["glued_grains"] < 150
        assert 0 < res["angle_of_repose"] < 60 and np.isfinite(res["angle_height_ratio"])
        assert f["results/units"].attrs["angle_of_repose"] == "degree"
        assert np.isfinite(f["observables/kinetic_energy/value"][...]).all()
    base = first_after_glue[:, 2] < 0.0006
    assert base.any() and np.array_equal(first_after_glue[base], last[base])  # (glued: not a bit moved)
    assert not np.array_equal(first_after_glue[~base], last[~base])
    assert np.hypot(last[:, 0], last[:, 1]).max() > 0.003 + 0.0006  # (out of the lifted cylinder)
    _run_until(scene, tmp_path / "cut", monkeypatch, lambda r: r.stage_index == 2 and r.stage_steps_done() >= 5000)
    run_scene(None, resume=tmp_path / "cut", quiet=True, device="cpu")
    with h5py.File(tmp_path / "cut" / "result.h5") as f:
        assert np.array_equal(f["particles/grains/position/value"][-1], last)


@pytest.mark.parametrize("change,message", [
    ("move_wall: {wall: cylinder, velocity: [0, 0, 0.2], time: 0.03}", "no wall 'cylinder' in a floor container"),
    ("move_wall: {wall: floor, time: 0.1}", "give a velocity (m/s) and a time, or remove: true"),
    ("move_wall: {wall: floor, velocity: [0, 0, 1]}", "a moving wall needs a time > 0"),
    ("glue: {}", "give one of below or above"),
])
def test_lab_stages_name_what_is_wrong(change, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        load_scene_text(WALL_HIT.replace("VZ", "0.0").replace("STAGE", change))


@pytest.mark.parametrize("container,message", [
    ("{shape: floor, material: wall, height: 0.01}", "only a cylinder has a height"),
    ("{shape: cylinder, diameter: 0.01, material: wall, bottom: 0.001}", "a bottom above the floor needs a height"),
])
def test_a_finite_cylinder_is_asked_for_whole(container, message):
    with pytest.raises(ConfigError, match=message):
        load_scene_text(WALL_HIT.replace("VZ", "0.0").replace("STAGE", "run: {time: 0.001}").replace(
            "{shape: floor, material: wall}", container))


SPINNER = """
name: spinner
precision: float64
time_step: 1.0e-7
materials:
  sand: {youngs_modulus: 1.0e8, poisson_ratio: 0.3, density: 2600}
  wall: {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}
contact: {rolling_model: epsd2, torsion: TORSION}
container: {shape: floor, material: wall}
grains:
  material: sand
  inline:
    - {position: [0.0, 0.0, 0.000499], radius: 0.0005, angular_velocity: [0.0, 0.0, 50.0]}
stages:
  - run: {time: 0.03}
output: {observables_every: 1000, vtk: false}
"""


@pytest.mark.parametrize("torsion", ["free", "resisted"])
def test_torsion_is_free_as_in_liggghts_or_resisted(tmp_path, torsion):
    """A grain spinning about the floor's normal on the floor: LIGGGHTS' EPSD2 (torsion free) never slows it;
    with ``contact.torsion: resisted`` the rolling spring takes the normal part of ω too, and its cap μ_r R m g
    stops it at the rate μ_r g/(0.4 R) = 2453 rad/s², in about 20 ms."""
    run_scene(load_scene_text(SPINNER.replace("TORSION", torsion)), out=tmp_path / torsion, quiet=True, device="cpu")
    with h5py.File(tmp_path / torsion / "result.h5") as f:
        w_z = f["particles/grains/angular_velocity/value"][-1, 0, 2]
    if torsion == "free":
        assert w_z == pytest.approx(50.0, rel=1e-9)
    else:
        assert abs(w_z) < 0.5


def test_a_heap_sweep_runs_each_scene_whole():
    """The calibration sweep (a scene with no relax or impact: no bed to share) plans 9 whole scenes."""
    from pathlib import Path

    from demwarp import sweep

    root = Path(__file__).resolve().parents[1]
    s = sweep.load_sweep(root / "scenarios" / "validation" / "sweep_repose_calibration.yaml")
    beds, runs = sweep.plan(s)
    assert not beds and len(runs) == 9
    assert all([next(iter(st)) for st in r["scene"]["stages"]][-1] == "heap" for r in runs)


POUR = """
name: pour-test
precision: mixed
seed: 2
""" + SAND_ON_STEEL + """container: {shape: floor, material: wall}
grains:
  material: sand
  inline: GRAINS
solver: {skin: 0.0003}
stages:
  - glue: {above: 0.01}
  - pour: {above: 0.01, rate: 2000, time: 0.01, velocity: [0, 0, -0.2]}
  - run: {time: 0.005}
output: {observables_every: 500, checkpoint_every: 0, vtk: false}
"""


def test_a_pour_lets_held_grains_fall_at_its_rate_lowest_first(tmp_path):
    """40 grains held on a lattice above 10 mm; a pour at 2000 grains/s for 10 ms lets 20 go, the lowest first,
    at the pour's velocity; the others stay where they are, still glued."""
    lattice = [(0.0015 * (i % 2), 0.0015 * ((i // 2) % 2), 0.011 + 0.0015 * (i // 4)) for i in range(40)]
    grains = "[" + ", ".join(f"{{position: [{x}, {y}, {z}], radius: 0.0005}}" for x, y, z in lattice) + "]"
    run_scene(load_scene_text(POUR.replace("GRAINS", grains)), out=tmp_path, quiet=True, device="cpu")
    with h5py.File(tmp_path / "result.h5") as f:
        first, last = f["particles/grains/position/value"][0], f["particles/grains/position/value"][-1]
        record = f["stages/01_pour"].attrs
        assert record["released"] == 20 and record["glued_left"] == 20
    fell = last[:, 2] < first[:, 2] - 1e-4
    assert fell.sum() == 20 and first[fell, 2].max() < first[~fell, 2].min()  # (the lowest 20)
    assert np.array_equal(first[~fell], last[~fell])


def _marked_scene(tmp_path, stages, output="output: {observables_every: 100, vtk: false}"):
    """WALL_HIT with gravity, grains from g.csv (two grains side by side at 5 mm, the first marked glued) and the
    ``stages`` given (YAML list items after the first dash)."""
    (tmp_path / "g.csv").write_text("x,y,z,radius,glued\n0,0,0.005,0.0005,1\n0.003,0,0.005,0.0005,0\n")
    scene = WALL_HIT.replace("  inline:\n    - {position: [0.0, 0.0, 0.00055], radius: 0.0005, velocity: [0.0, 0.0, VZ]}",
                             "  file: g.csv").replace("gravity: [0.0, 0.0, 0.0]", "gravity: [0.0, 0.0, -9.81]")
    return scene.replace("STAGE", stages).replace("output: {observables_every: 100, vtk: false}", output).replace(
        "interactions:\n", "interactions:\n  - {between: [sand, sand], restitution: 0.6, friction: 0.5, rolling_friction: 0.1}\n")


def test_a_grains_file_marks_the_grains_to_glue(tmp_path):
    """A CSV's glued column chooses the grains ``glue: {marked: true}`` fixes: the marked one hangs where it was,
    the other falls; without the column the stage says so."""
    scene = _marked_scene(tmp_path, "glue: {marked: true}\n  - run: {time: 0.01}")
    run_scene(load_scene_text(scene, base_dir=str(tmp_path)), out=tmp_path / "run", quiet=True, device="cpu")
    with h5py.File(tmp_path / "run" / "result.h5") as f:
        z = f["particles/grains/position/value"][-1, :, 2]
    assert z[0] == 0.005 and z[1] < 0.005 - 4e-4
    (tmp_path / "h.csv").write_text("x,y,z,radius\n0,0,0.005,0.0005\n")
    with pytest.raises(ConfigError, match="no glued column"):
        run_scene(load_scene_text(scene.replace("g.csv", "h.csv"), base_dir=str(tmp_path)), out=tmp_path / "r2",
                  quiet=True, device="cpu")


def test_a_resumed_run_keeps_the_grains_files_marks(tmp_path, monkeypatch):
    """Stopped before its glue stage and resumed from the checkpoint, a run still knows which grains the file marked
    (the checkpoint stores the glued column): it glues them and ends as the straight run, bit for bit."""
    scene = _marked_scene(tmp_path, "run: {time: 0.002}\n  - glue: {marked: true}\n  - run: {time: 0.004}",
                          output="output: {observables_every: 100, checkpoint_every: 500, vtk: false}")
    scene = load_scene_text(scene, base_dir=str(tmp_path))
    run_scene(scene, out=tmp_path / "straight", quiet=True, device="cpu")
    _run_until(scene, tmp_path / "cut", monkeypatch, lambda r: r.solver.step_count >= 1000)
    run_scene(None, resume=tmp_path / "cut", quiet=True, device="cpu")
    with h5py.File(tmp_path / "straight" / "result.h5") as a, h5py.File(tmp_path / "cut" / "result.h5") as b:
        assert a["stages/01_glue"].attrs["glued"] == 1 == b["stages/01_glue"].attrs["glued"]
        za, zb = (f["particles/grains/position/value"][-1] for f in (a, b))
    assert np.array_equal(za, zb)
