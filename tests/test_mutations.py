"""Mutation suite (issue 6): a valid impact scene broken in many ways. Each broken scene must stop with exit status 2
and exactly one line, ``error: …``, naming the key (with the file line) or the cause — never a traceback; each
mutation that leaves the scene valid must run to the end (exit status 0)."""

import copy
from pathlib import Path

import pytest
import yaml

from demwarp.scenario import main

ROOT = Path(__file__).resolve().parents[1]


def _base():
    s = yaml.safe_load((ROOT / "scenarios" / "impact.yaml").read_text())
    s["container"]["diameter"] = 0.02
    s["grains"]["count"] = 150
    s["stages"] = [{"settle": {"friction": 0.1, "max_time": 0.01, "kinetic_energy_per_grain": 1.0e-9}},
                   {"trim": {}}, {"relax": {"time": 0.0005}},
                   {"impact": {"projectile": {"material": "steel", "diameter": 0.005, "drop_height": 0.05},
                               "duration": 0.001}}]
    s["output"] = {"directory": "unused", "observables_every": 100, "vtk": False}
    return s


def _set(path, value):
    def mutate(s):
        node = s
        keys = path.split(".")
        for k in keys[:-1]:
            node = node[int(k)] if isinstance(node, list) else node[k]
        last = keys[-1]
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value
    return mutate


def _delete(path):
    def mutate(s):
        node = s
        keys = path.split(".")
        for k in keys[:-1]:
            node = node[int(k)] if isinstance(node, list) else node[k]
        del node[int(keys[-1]) if isinstance(node, list) else keys[-1]]
    return mutate


def _stages(*stages):
    return _set("stages", list(stages))


SETTLE = {"settle": {"max_time": 0.01}}
IMPACT = {"impact": {"projectile": {"material": "steel", "diameter": 0.005, "drop_height": 0.05}, "duration": 0.001}}

# (id, mutation, words that the one error line must contain)
BROKEN = [
    # types
    ("name-list", _set("name", [1, 2]), "name"),
    ("precision-number", _set("precision", 32), "precision"),
    ("seed-float", _set("seed", 1.5), "seed"),
    ("seed-text", _set("seed", "one"), "seed"),
    ("gravity-text", _set("gravity", "down"), "gravity"),
    ("gravity-two", _set("gravity", [0.0, -9.81]), "gravity"),
    ("gravity-nan", _set("gravity", [0.0, 0.0, float("nan")]), "gravity"),
    ("time-step-text", _set("time_step", "small"), "time_step"),
    ("rayleigh-fraction-text", _set("time_step", {"rayleigh_fraction": "a tenth"}), "time_step.rayleigh_fraction"),
    ("materials-list", _set("materials", ["sand", "steel"]), "materials"),
    ("density-text", _set("materials.sand.density", "light"), "materials.sand.density"),
    ("modulus-bool", _set("materials.sand.youngs_modulus", True), "materials.sand.youngs_modulus"),
    ("interactions-mapping", _set("interactions", {"between": ["sand", "sand"]}), "interactions"),
    ("between-one", _set("interactions.0.between", ["sand"]), "interactions[0].between"),
    ("friction-text", _set("interactions.0.friction", "rough"), "interactions[0].friction"),
    ("rolling-model-number", _set("contact.rolling_model", 2), "contact.rolling_model"),
    ("tangential-damping-text", _set("contact.tangential_damping", "yes please"), "contact.tangential_damping"),
    ("container-text", _set("container", "cylinder"), "container"),
    ("grains-count-float", _set("grains.count", 150.5), "grains.count"),
    ("diameters-text", _set("grains.diameters", "small"), "grains.diameters"),
    ("stages-mapping", _set("stages", {"settle": {}}), "stages"),
    ("stage-two-kinds", _set("stages.0", {"settle": {}, "trim": {}}), "stages[0]"),
    ("drop-height-text", _set("stages.3.impact.projectile.drop_height", "high"),
     "stages[3].impact.projectile.drop_height"),
    ("spin-two", _set("stages.3.impact.projectile.spin", [1.0, 2.0]), "stages[3].impact.projectile.spin"),
    ("output-every-float", _set("output.observables_every", 10.5), "output.observables_every"),
    ("vtk-number", _set("output.vtk", 3), "output.vtk"),
    # ranges
    ("density-negative", _set("materials.sand.density", -2600), "materials.sand.density"),
    ("modulus-zero", _set("materials.steel.youngs_modulus", 0), "materials.steel.youngs_modulus"),
    ("poisson-half", _set("materials.sand.poisson_ratio", 0.5), "materials.sand.poisson_ratio"),
    ("restitution-zero", _set("interactions.0.restitution", 0.0), "interactions[0].restitution"),
    ("restitution-above-one", _set("interactions.1.restitution", 1.5), "interactions[1].restitution"),
    ("rolling-negative", _set("interactions.0.rolling_friction", -0.1), "interactions[0].rolling_friction"),
    ("time-step-negative", _set("time_step", -1e-6), "time_step"),
    ("time-step-unstable", _set("time_step", 1e-3), "time_step"),
    ("rayleigh-fraction-unstable", _set("time_step", {"rayleigh_fraction": 0.9}), "time_step"),
    ("count-zero", _set("grains.count", 0), "grains.count"),
    ("diameter-negative", _set("grains.diameters", [-0.001, 0.002]), "grains.diameters"),
    ("weights-mismatch", _set("grains.weights", [1, 2]), "grains.weights"),
    ("weights-negative", _set("grains.weights", [1, 1, -1, 1, 1]), "grains.weights"),
    ("settle-time-negative", _set("stages.0.settle.max_time", -1.0), "stages[0].settle.max_time"),
    ("relax-time-zero", _set("stages.2.relax.time", 0.0), "stages[2].relax.time"),
    ("impact-duration-zero", _set("stages.3.impact.duration", 0.0), "stages[3].impact.duration"),
    ("projectile-diameter-zero", _set("stages.3.impact.projectile.diameter", 0.0),
     "stages[3].impact.projectile.diameter"),
    ("drop-height-negative", _set("stages.3.impact.projectile.drop_height", -0.1),
     "stages[3].impact.projectile.drop_height"),
    ("spin-ratio-negative", _set("stages.3.impact.projectile.spin", {"ratio": -1.0}),
     "stages[3].impact.projectile.spin.ratio"),
    ("spin-axis-zero", _set("stages.3.impact.projectile.spin", {"ratio": 1.0, "axis": [0, 0, 0]}),
     "stages[3].impact.projectile.spin.axis"),
    ("skin-negative", _set("solver", {"skin": -0.001}), "solver.skin"),
    ("block-steps-zero", _set("solver", {"block_steps": 0}), "solver.block_steps"),
    ("pair-list-unknown", _set("solver", {"pair_list": "halve"}), "solver.pair_list"),
    ("slot-layout-unknown", _set("solver", {"slot_layout": "columns"}), "solver.slot_layout"),
    ("body-contacts-unknown", _set("solver", {"body_contacts": "separate"}), "solver.body_contacts"),
    # missing keys
    ("no-materials", _delete("materials"), "materials"),
    ("no-density", _delete("materials.sand.density"), "materials.sand.density"),
    ("no-interactions", _delete("interactions"), "interactions"),
    ("no-restitution", _delete("interactions.0.restitution"), "interactions[0].restitution"),
    ("missing-pair", _delete("interactions.1"), "sand-steel"),
    ("no-grains", _delete("grains"), "grains"),
    ("no-grain-material", _delete("grains.material"), "grains.material"),
    ("no-stages", _delete("stages"), "stages"),
    ("no-projectile", _delete("stages.3.impact.projectile"), "stages[3].impact.projectile"),
    ("no-projectile-diameter", _delete("stages.3.impact.projectile.diameter"),
     "stages[3].impact.projectile.diameter"),
    ("no-cylinder-diameter", _delete("container.diameter"), "container.diameter"),
    # unknown keys and names
    ("unknown-top-key", _set("colour", "red"), "colour"),
    ("misspelt-stage", _set("stages.0", {"setle": {}}), "stages[0]"),
    ("misspelt-settle-key", _set("stages.0.settle.max_tme", 0.1), "stages[0].settle.max_tme"),
    ("misspelt-material-key", _set("materials.sand.densty", 2600), "materials.sand.densty"),
    ("unknown-contact-key", _set("contact.hertz", True), "contact.hertz"),
    ("unknown-grain-material", _set("grains.material", "glass"), "grains.material"),
    ("unknown-projectile-material", _set("stages.3.impact.projectile.material", "gold"),
     "stages[3].impact.projectile.material"),
    ("unknown-wall-material", _set("container.material", "concrete"), "container.material"),
    ("unknown-interaction-material", _set("interactions.0.between", ["sand", "clay"]), "interactions[0].between"),
    ("unknown-shape", _set("container.shape", "sphere"), "container.shape"),
    ("unknown-precision", _set("precision", "float16"), "precision"),
    ("unknown-device", _set("device", "tpu"), "device"),
    ("unknown-rolling-model", _set("contact.rolling_model", "epsd3"), "contact.rolling_model"),
    ("unknown-friction-cap", _set("contact.friction_cap", "never"), "contact.friction_cap"),
    # stage order
    ("trim-before-settle", _stages({"trim": {}}, SETTLE), "stages"),
    ("two-impacts", _stages(SETTLE, IMPACT, IMPACT), "stages"),
    ("empty-stages", _stages(), "stages"),
    # impossible geometry
    ("container-too-narrow", _set("container.diameter", 0.002), "container"),
    ("bed-wider-than-container", lambda s: (_set("container.diameter", 0.002)(s),
                                            _set("stages.3.impact.projectile.diameter", 0.001)(s)),
     "narrower than one grain lattice cell"),
    ("projectile-wider-than-container", _set("stages.3.impact.projectile.diameter", 0.05),
     "stages[3].impact.projectile.diameter"),
    ("box-one-side", _set("container", {"shape": "box", "size": [0.02], "material": "wall"}), "container.size"),
    ("projectile-outside", _set("stages.3.impact.projectile.position", [0.5, 0.0]),
     "stages[3].impact.projectile.position"),
    ("projectile-position-3d", _set("stages.3.impact.projectile.position", [0.0, 0.0, 0.1]),
     "stages[3].impact.projectile.position"),
    # missing files
    ("missing-grain-file", _set("grains", {"file": "no/such/bed.h5"}), "no/such/bed.h5"),
    ("missing-csv", _set("grains", {"file": "no/such/grains.csv", "material": "sand"}), "no/such/grains.csv"),
]

VALID = [
    ("float64", _set("precision", "float64")),
    ("cdt-rolling", _set("contact.rolling_model", "cdt")),
    ("no-rolling", _set("contact.rolling_model", "none")),
    ("frictionless", _set("interactions", [{"between": [a, b], "restitution": 0.6, "friction": 0.0,
                                            "rolling_friction": 0.0} for a, b in
                                           (("sand", "sand"), ("sand", "steel"), ("sand", "wall"),
                                            ("steel", "wall"))])),
    ("spin-ratio", _set("stages.3.impact.projectile.spin", {"ratio": 1.0, "axis": [0.0, 1.0, 0.0]})),
    ("box", _set("container", {"shape": "box", "size": [0.02, 0.02], "material": "wall"})),
]


def _run(tmp_path, scene, capsys, text=None):
    path = tmp_path / "scene.yaml"
    path.write_text(text if text is not None else yaml.safe_dump(scene, sort_keys=False))
    code = main([str(path), "--quiet", "--device", "cpu", "--out", str(tmp_path / "out")])
    err = [line for line in capsys.readouterr().err.strip().splitlines() if line]
    return code, err


def test_there_are_at_least_fifty_mutations():
    assert len(BROKEN) + 2 >= 50  # (+ the two broken-YAML texts below)


@pytest.mark.parametrize("mutate,words", [b[1:] for b in BROKEN], ids=[b[0] for b in BROKEN])
def test_broken_scene_is_one_line_error(mutate, words, tmp_path, capsys):
    scene = _base()
    mutate(scene)
    code, err = _run(tmp_path, scene, capsys)
    assert code == 2, err
    assert len(err) == 1, err
    assert err[0].startswith("error: ") and "Traceback" not in err[0]
    assert words in err[0], err[0]


@pytest.mark.parametrize("text,words", [
    ("name: x\nmaterials: {sand: {density: 1\n", "YAML syntax error"),
    ("name: x\n\tmaterials: {}\n", "YAML syntax error"),
], ids=["unclosed-brace", "tab-indent"])
def test_broken_yaml_is_one_line_error(text, words, tmp_path, capsys):
    code, err = _run(tmp_path, None, capsys, text=text)
    assert code == 2 and len(err) == 1 and words in err[0] and "scene.yaml:" in err[0], err


@pytest.mark.parametrize("mutate", [v[1] for v in VALID], ids=[v[0] for v in VALID])
def test_valid_mutation_runs(mutate, tmp_path, capsys):
    scene = _base()
    mutate(scene)
    code, err = _run(tmp_path, scene, capsys)
    assert code == 0, err
    assert (tmp_path / "out" / "result.h5").exists()


def test_off_axis_impact_lands_where_asked(tmp_path, capsys):
    """``projectile.position`` puts the impact point off the axis: the projectile starts above (x, y), and the
    run's table row records the point (the crater is measured about it)."""
    import h5py

    from demwarp import results

    scene = _base()
    _set("stages.3.impact.projectile.position", [0.002, -0.001])(scene)
    code, err = _run(tmp_path, scene, capsys)
    assert code == 0, err
    with h5py.File(tmp_path / "out" / "result.h5") as f:
        first = f["observables/projectile/position/value"][0]
    assert first[:2] == pytest.approx([0.002, -0.001], abs=1e-9)
    row = results.table(tmp_path)[0]
    assert (row["impact_x"], row["impact_y"]) == (0.002, -0.001)


def test_base_scene_runs(tmp_path, capsys):
    code, err = _run(tmp_path, copy.deepcopy(_base()), capsys)
    assert code == 0, err


def test_overlapping_initial_grains_are_refused(tmp_path, capsys):
    """Two inline grains overlapping by half a radius: one error line naming grains and the overlap, exit 2,
    before any output is written."""
    scene = _base()
    scene["grains"] = {"material": "sand", "inline": [{"position": [0.0, 0.0, 0.002], "radius": 0.001},
                                                      {"position": [0.0015, 0.0, 0.002], "radius": 0.001}]}
    scene["stages"] = [{"run": {"steps": 10}}]
    code, err = _run(tmp_path, scene, capsys)
    assert code == 2 and len(err) == 1, err
    assert "overlap" in err[0] and "grains 0 and 1" in err[0] and "0.5" in err[0]
    assert not (tmp_path / "out" / "result.h5").exists()


def test_explosion_stops_the_run(tmp_path, capsys):
    """A grain that grows faster than solver.max_speed stops the run (exit 3) with the last good state checkpointed
    (falling from just below the limit: one that starts above it is bad input)."""
    scene = _base()
    scene["grains"] = {"material": "sand", "inline": [{"position": [0.0, 0.0, 0.5], "radius": 0.001,
                                                       "velocity": [0.0, 0.0, -19.99]}]}
    scene["solver"] = {"max_speed": 20.0}
    scene["stages"] = [{"run": {"steps": 1000}}]
    code, err = _run(tmp_path, scene, capsys)
    assert code == 3, err
    assert "max_speed" in err[-1] and "explosion" in err[-1]
    assert (tmp_path / "out" / "checkpoint.h5").exists()


# --set overrides of shipped scenes (a validation case, and a generated bed's stages), by the command line
SCENE = ROOT / "scenarios" / "validation" / "chung_test2_al.yaml"
BED_SCENE = ROOT / "scenarios" / "bed_small.yaml"
BAD_OVERRIDES = [
    (SCENE, "materials.al_alloy.youngs_modulus=-1", "materials.al_alloy.youngs_modulus", "> 0"),
    (SCENE, "materials.al_alloy.youngs_modulus=0", "materials.al_alloy.youngs_modulus", "> 0"),
    (SCENE, "materials.al_alloy.poisson_ratio=0.5", "materials.al_alloy.poisson_ratio", "[0, 0.5)"),
    (SCENE, "materials.al_alloy.poisson_ratio=-0.1", "materials.al_alloy.poisson_ratio", "[0, 0.5)"),
    (SCENE, "interactions.0.restitution=0.05", "interactions[0].restitution", "(0.05, 1]"),
    (SCENE, "interactions.0.restitution=1.2", "interactions[0].restitution", "(0.05, 1]"),
    (SCENE, "interactions.0.friction=-0.2", "interactions[0].friction", "≥ 0"),
    (SCENE, "materials.al_alloy.youngs_modul=1", "materials.al_alloy.youngs_modul", "did you mean 'youngs_modulus'"),
    (SCENE, "contact.rolling_modle=cdt", "contact.rolling_modle", "did you mean 'rolling_model'"),
    (SCENE, "contact.rolling_model=epsd9", "contact.rolling_model", "did you mean 'epsd2'"),
    (SCENE, "materials.al_alloy.density=heavy", "materials.al_alloy.density", "must be a number"),
    (SCENE, "contact.limit_force=3", "contact.limit_force", "true or false"),
    (SCENE, "gravity=[0, 0]", "gravity", "3 finite numbers"),
    (SCENE, "precision=float16", "precision", "mixed, float32, float64"),
    (SCENE, "interactions.0.between=[al_alloy, steel]", "interactions[0].between", "unknown material 'steel'"),
    (SCENE, "interactions.0.between=[al_alloy, al_alloy]", "interactions", "no interaction between al_alloy-rigid"),
    (SCENE, "time_step=1e-3", "time_step", "stability limit"),
    (SCENE, "time_step=-1e-6", "time_step", "> 0"),
    (SCENE, "stages.run.time=abc", "stages[0].run.time", "must be a number"),
    (SCENE, "container.shape=cylinder", "container.diameter", "required for shape cylinder"),
    (SCENE, "grains.inline.0.radius=0", "grains.inline[0].radius", "> 0"),
    (SCENE, "device=gpu", "device", "auto, cpu, cuda"),
    (BED_SCENE, "stages.settle.max_time=-1", "stages[0].settle.max_time", "> 0"),
    (BED_SCENE, "stages.settle.frictoin=0.1", "stages[0].settle.frictoin", "did you mean 'friction'"),
    (BED_SCENE, "stages.relax.time=0", "stages[2].relax.time", "> 0"),
    (BED_SCENE, "grains.weights=[1, 2]", "grains.weights", "one weight per diameter"),
    (BED_SCENE, "grains.diameters=[0.001, -0.002, 0.003]", "grains.diameters", "> 0"),
    (BED_SCENE, "container.shape=floor", "container.shape", "cylinder or box"),
]


@pytest.mark.parametrize("path,override,key,words", BAD_OVERRIDES,
                         ids=[f"{p.stem}:{o.split('=')[0]}={o.split('=', 1)[1][:12]}" for p, o, _, _ in BAD_OVERRIDES])
def test_bad_override_is_one_line_naming_the_key(path, override, key, words, tmp_path, capsys):
    """Each bad value stops with exit status 2 and one line naming the key (with the file line), no traceback."""
    code = main([str(path), "--quiet", "--out", str(tmp_path), "--set", override])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1, err
    assert key in err[0] and words in err[0], err[0]
    assert err[0].startswith("error: ") and "Traceback" not in err[0]
    if key != "device":
        assert f"{path.name}:" in err[0]


def test_broken_yaml_names_the_line(tmp_path, capsys):
    """A YAML syntax error names the file line."""
    p = tmp_path / "bad.yaml"
    p.write_text("materials:\n  a: {youngs_modulus: 1.0e9\nstages: []\n")
    assert main([str(p), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml:" in err and "YAML syntax error" in err


def test_missing_scene_file(capsys):
    """A scene path that does not exist is a one-line error."""
    assert main(["no/such/scene.yaml", "--quiet"]) == 2
    assert "scene file not found" in capsys.readouterr().err
