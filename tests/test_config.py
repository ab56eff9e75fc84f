"""Scene files: YAML 1.2 floats, --set overrides, and bad input that stops with one line naming the key."""

import subprocess
import sys
from pathlib import Path

import pytest

from demwarp.config import apply_override, load_scene, load_scene_text, load_yaml, validate
from demwarp.errors import ConfigError
from demwarp.scenario import main

ROOT = Path(__file__).resolve().parents[1]
VALIDATION = ROOT / "scenarios" / "validation"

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
    """A minimal scene gets LIGGGHTS 3.8 defaults (docs/physics.md §11)."""
    sc = load_scene(SCENE)
    assert sc.contact.rolling_model == "epsd2" and not sc.contact.limit_force
    assert sc.contact.tangential_damping and sc.contact.friction_cap == "spring"


def test_all_problems_reported():
    """Validation collects every problem, not only the first."""
    text = SCENE.read_text().replace("density: 2699}", "density: -1}").replace("restitution: 1.0", "restitution: 9")
    with pytest.raises(ConfigError) as exc:
        load_scene_text(text)
    assert len(exc.value.problems) == 3  # two densities and one restitution


def test_time_step_above_ten_percent_of_rayleigh_warns(caplog):
    """A time step above 10 % of the Rayleigh time warns but runs (docs/design.md §3)."""
    from demwarp.core.grains import load_grains
    from demwarp.core.model import build_model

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
