"""The command's conventions: ``demwarp`` (the console script) and ``python -m demwarp.scenario`` are one command;
``--version``; a usage line naming the command as it was called; ``--resume DIR`` alone; no CUDA warning on a CPU
run."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import demwarp

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "scenarios" / "validation" / "chung_test1_glass.yaml"
CONSOLE = shutil.which("demwarp")
COMMANDS = {"console": [CONSOLE] if CONSOLE else None, "module": [sys.executable, "-m", "demwarp.scenario"]}


def _command(kind):
    if COMMANDS[kind] is None:
        pytest.fail("the demwarp console script is not installed (pip install -e . puts it on PATH)")
    return COMMANDS[kind]


def _run(kind, *args, cwd=ROOT):
    return subprocess.run([*_command(kind), *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=600)


@pytest.mark.parametrize("kind", COMMANDS)
def test_version(kind):
    r = _run(kind, "--version")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"demwarp {demwarp.__version__} (warp-lang "), r.stdout


@pytest.mark.parametrize("kind, name", [("console", "demwarp"), ("module", "python -m demwarp.scenario")])
def test_usage_names_the_command_as_called(kind, name):
    r = _run(kind, "--help")
    assert r.returncode == 0 and r.stdout.startswith(f"usage: {name} "), r.stdout[:200]


def test_a_cpu_run_then_resume_dir_alone(tmp_path):
    """A CPU run prints no Warp CUDA warning (the machine may have no driver); ``demwarp --resume DIR`` without a
    scene continues (here: a finished run, nothing left to do) and exits 0."""
    out = tmp_path / "run"
    r = _run("console", SCENE, "--device", "cpu", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "CUDA warning" not in r.stderr and "Could not find" not in r.stderr, r.stderr
    assert (out / "result.h5").is_file()
    r = _run("console", "--resume", out, "--device", "cpu", "--quiet")
    assert r.returncode == 0, r.stderr
    assert "CUDA warning" not in r.stderr, r.stderr
