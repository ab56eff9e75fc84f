"""demwarp.run: a scene from Python (file, text or Scene) returns its open result; log lines reach the caller's
logging; bad input raises the CLI's errors."""

import logging
from pathlib import Path

import pytest

import demwarp
from demwarp.config import load_scene
from demwarp.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "scenarios" / "validation" / "chung_test1_glass.yaml"


def test_run_a_scene_file_returns_its_result(tmp_path, caplog):
    """The Chung & Ooi head-on impact, from its file with an override, in a folder of our choosing: the result
    is open on that folder's result.h5, its stages and observables readable, and the stage log lines reach the
    caller's logging."""
    with caplog.at_level(logging.INFO, logger="demwarp"), \
            demwarp.run(SCENE, overrides=["output.vtk=false"], device="cpu", out=tmp_path / "run") as r:
        assert Path(r.path) == tmp_path / "run" / "result.h5"
        assert r.scene.name == "chung-test1-glass" and r.scene.output.vtk is False
        assert list(r.stages) == ["00_run"] and r.stages["00_run"]["steps"] == 300
        t, ke = r.observable("kinetic_energy")
        assert len(t) > 10 and ke[-1] == pytest.approx(ke[0], rel=1e-3)  # (elastic: e = 1)
    lines = [rec.getMessage() for rec in caplog.records if rec.name.startswith("demwarp")]
    assert any("2 grains on cpu" in x for x in lines) and any(x.startswith("output:") for x in lines)


def test_run_scene_text_and_a_scene_object(tmp_path):
    """YAML text runs like a file (paths relative to the current directory); a Scene object runs as it is."""
    text = SCENE.read_text().replace("time: 6.0e-5", "time: 2.0e-6")
    with demwarp.run(text, device="cpu", out=tmp_path / "text", overrides=["output.vtk=false"]) as r:
        assert r.stages["00_run"]["steps"] == 10
    scene = load_scene(SCENE, overrides=["stages.run.time=4.0e-6", "output.vtk=false"])
    with demwarp.run(scene, device="cpu", out=tmp_path / "obj") as r:
        assert r.stages["00_run"]["steps"] == 20


def test_run_refuses_bad_input_before_any_file(tmp_path):
    with pytest.raises(ConfigError, match="grains.count"):
        demwarp.run(SCENE, overrides=["grains.count=-1"], out=tmp_path / "bad")
    with pytest.raises(TypeError, match="scene must be a path"):
        demwarp.run(42)
    with pytest.raises(ValueError, match="overrides apply to a scene file"):
        demwarp.run(load_scene(SCENE), overrides=["seed=2"])
    assert not (tmp_path / "bad").exists()
