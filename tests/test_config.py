"""Scene files: YAML 1.2 floats, --set overrides, and bad input that stops with one line naming the key."""

import subprocess
import sys

import pytest

from conftest import ROOT, VALIDATION
from demwarp.config import apply_override, load_scene, load_scene_text, load_yaml, validate
from demwarp.errors import ConfigError
from demwarp.scenario import main

SCENE = VALIDATION / "chung_test2_al.yaml"


def test_yaml12_floats():
    """1e-6 and 1.0e8 are floats (YAML 1.2), not strings as in stock PyYAML; integers stay integers."""
    d = load_yaml("a: 1e-6\nb: 1.0e8\nc: 3\nd: .5\ne: -2.5E+3\nf: 1_000\n")
    assert d["a"] == 1e-6 and isinstance(d["a"], float)
    assert d["b"] == 1.0e8 and isinstance(d["b"], float)
    assert d["c"] == 3 and isinstance(d["c"], int)
    assert d["d"] == 0.5 and d["e"] == -2500.0
    assert d["f"] == "1_000"  # YAML 1.2 has no digit separators


def test_set_overrides_dotted_keys_and_stages():
    """--set reaches mapping keys, list items and stages by kind, by kind#k and by index."""
    text = "materials: {a: {youngs_modulus: 1.0e9, poisson_ratio: 0.3, density: 1000}}\n" \
           "stages:\n  - run: {time: 0.1}\n  - run: {steps: 5}\n"
    raw = load_yaml(text)
    apply_override(raw, "materials.a.density=2e3")
    apply_override(raw, "stages.run#2.steps=7")
    apply_override(raw, "stages.0.time=0.25")
    assert raw["materials"]["a"]["density"] == 2000.0
    assert raw["stages"][1]["run"]["steps"] == 7
    assert raw["stages"][0]["run"]["time"] == 0.25
    with pytest.raises(ConfigError, match="2 stages of kind 'run'"):
        apply_override(raw, "stages.run.time=1")


def test_resolved_defaults():
    """A minimal scene gets LIGGGHTS 3.8 defaults (physics.md §11)."""
    sc = load_scene(SCENE)
    assert sc.contact.rolling_model == "epsd2" and not sc.contact.limit_force
    assert sc.contact.tangential_damping and sc.contact.friction_cap == "spring"


BAD = [
    ("materials.al_alloy.youngs_modulus=-1", "materials.al_alloy.youngs_modulus", "> 0"),
    ("materials.al_alloy.youngs_modulus=0", "materials.al_alloy.youngs_modulus", "> 0"),
    ("materials.al_alloy.poisson_ratio=0.5", "materials.al_alloy.poisson_ratio", "[0, 0.5)"),
    ("materials.al_alloy.poisson_ratio=-0.1", "materials.al_alloy.poisson_ratio", "[0, 0.5)"),
    ("interactions.0.restitution=0.05", "interactions[0].restitution", "(0.05, 1]"),
    ("interactions.0.restitution=1.2", "interactions[0].restitution", "(0.05, 1]"),
    ("interactions.0.friction=-0.2", "interactions[0].friction", "≥ 0"),
    ("materials.al_alloy.youngs_modul=1", "materials.al_alloy.youngs_modul", "did you mean 'youngs_modulus'"),
    ("contact.rolling_modle=cdt", "contact.rolling_modle", "did you mean 'rolling_model'"),
    ("contact.rolling_model=epsd9", "contact.rolling_model", "did you mean 'epsd2'"),
    ("materials.al_alloy.density=heavy", "materials.al_alloy.density", "must be a number"),
    ("contact.limit_force=3", "contact.limit_force", "true or false"),
    ("gravity=[0, 0]", "gravity", "3 finite numbers"),
    ("precision=float16", "precision", "mixed, float32, float64"),
    ("interactions.0.between=[al_alloy, steel]", "interactions[0].between", "unknown material 'steel'"),
    ("interactions.0.between=[al_alloy, al_alloy]", "interactions", "no interaction between al_alloy-rigid"),
    ("time_step=1e-3", "time_step", "stability limit"),
    ("time_step=-1e-6", "time_step", "> 0"),
    ("stages.run.time=abc", "stages[0].run.time", "must be a number"),
    ("container.shape=cylinder", "container.diameter", "required for shape cylinder"),
    ("grains.inline.0.radius=0", "grains.inline[0].radius", "> 0"),
    ("device=gpu", "device", "auto, cpu, cuda"),
]


@pytest.mark.parametrize("override,key,words", BAD)
def test_bad_input_is_one_line_naming_the_key(override, key, words, tmp_path, capsys):
    """Each bad value stops with exit status 2 and one line naming the key (with the file line), no traceback."""
    code = main([str(SCENE), "--quiet", "--out", str(tmp_path), "--set", override])
    err = capsys.readouterr().err.strip().splitlines()
    err = [line for line in err if not line.startswith("Warp CUDA warning")]
    assert code == 2
    assert len(err) == 1, err
    assert key in err[0] and words in err[0]
    assert err[0].startswith("error: ")
    assert "Traceback" not in err[0]
    if key != "device":
        assert "chung_test2_al.yaml:" in err[0]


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


def test_all_problems_reported():
    """Validation collects every problem, not only the first."""
    text = SCENE.read_text().replace("density: 2699}", "density: -1}").replace("restitution: 1.0", "restitution: 9")
    with pytest.raises(ConfigError) as exc:
        load_scene_text(text)
    assert len(exc.value.problems) == 3  # two densities and one restitution


def test_time_step_above_ten_percent_of_rayleigh_warns(caplog):
    """A time step above 10 % of the Rayleigh time warns but runs (DESIGN §3)."""
    from demwarp.grains import load_grains
    from demwarp.model import build_model

    sc = load_scene(SCENE, ["time_step=1.5e-5"])
    with caplog.at_level("WARNING"):
        model = build_model(sc, load_grains(sc, tuple(sc.materials)))
    assert 0.1 < model.time_step / model.rayleigh_time < 0.5
    assert any("Rayleigh time" in r.message for r in caplog.records)


def test_cli_subprocess_exit_status_and_no_traceback(tmp_path):
    """`python -m demwarp.scenario` with a bad key exits non-zero with one error line and no traceback."""
    r = subprocess.run([sys.executable, "-m", "demwarp.scenario", str(SCENE), "--quiet", "--out", str(tmp_path),
                        "--set", "materials.al_alloy.poisson_ratio=0.7"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert "materials.al_alloy.poisson_ratio" in r.stderr


def test_validate_rejects_unknown_top_level_key():
    """An unknown top-level key is an error with a suggestion."""
    raw = load_yaml(SCENE.read_text() + "outputs: {}\n")
    with pytest.raises(ConfigError, match="did you mean 'output'"):
        validate(raw)


def test_no_grains_is_an_error(tmp_path, capsys):
    """A scene without grains (an empty inline list) stops with one line naming grains."""
    p = tmp_path / "empty.yaml"
    p.write_text("time_step: 1.0e-6\nmaterials:\n  a: {youngs_modulus: 1.0e9, poisson_ratio: 0.3, density: 1000}\n"
                 "grains: {inline: [], material: a}\nstages:\n  - run: {steps: 10}\n")
    assert main([str(p), "--quiet", "--out", str(tmp_path / "o")]) == 2
    assert "grains" in capsys.readouterr().err
