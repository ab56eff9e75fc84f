"""Checkpoints: a run stopped and resumed equals a straight run bit for bit (CPU); SIGTERM leaves a
readable result and a checkpoint that resumes."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
from test_stages import BED

from demwarp.config import load_scene_text
from demwarp.pipeline import runner as runner_module
from demwarp.scenario import run_scene

ROOT = Path(__file__).resolve().parents[1]

SHORT = BED.replace("max_time: 0.4", "max_time: 0.1")


def _final(path):
    with h5py.File(path / "result.h5") as f:
        return (f["particles/grains/position/value"][-1], f["particles/grains/velocity/value"][-1],
                f["observables/kinetic_energy/value"][...], f["observables/kinetic_energy/step"][...])


def _run_until(scene, out, monkeypatch, stop_when):
    """Run ``scene`` into ``out`` and ask it to stop at the first sample where ``stop_when(runner)`` holds."""
    original = runner_module.Runner.sample

    def sample_then_stop(self):
        result = original(self)
        if stop_when(self) and not self.stop_requested:
            self.request_stop()
        return result

    monkeypatch.setattr(runner_module.Runner, "sample", sample_then_stop)
    try:
        run_scene(scene, out=out, quiet=True, device="cpu")
        raise AssertionError("the run was not interrupted")
    except runner_module.Interrupted:
        pass
    finally:
        monkeypatch.setattr(runner_module.Runner, "sample", original)


def test_resume_equals_straight_run(tmp_path, monkeypatch):
    """Stopped inside settle and resumed (through trim and relax), the run ends bit-identical to a straight one."""
    scene = load_scene_text(SHORT)
    run_scene(scene, out=tmp_path / "straight", quiet=True, device="cpu")
    _run_until(scene, tmp_path / "cut", monkeypatch, lambda r: r.solver.step_count >= 3000)
    with h5py.File(tmp_path / "cut" / "checkpoint.h5") as f:
        assert f.attrs["step"] == 3000 and f.attrs["stage_index"] == 0
    run_scene(None, resume=tmp_path / "cut", quiet=True, device="cpu")
    a, b = _final(tmp_path / "straight"), _final(tmp_path / "cut")
    for x, y in zip(a, b):
        assert np.array_equal(x, y)


def test_sigterm_checkpoints_and_resumes(tmp_path):
    """SIGTERM mid-stage: exit status 130, a readable result.h5 and a checkpoint; --resume then finishes (0)."""
    scene = tmp_path / "long.yaml"
    scene.write_text(BED.replace("  - settle: {friction: 0.2, max_time: 0.4, kinetic_energy_per_grain: 2.0e-9, "
                                 "check_every: 0.01}\n  - trim: {}\n  - relax: {time: 0.005}\n",
                                 "  - run: {steps: 20}\n  - run: {steps: 20000}\n"))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "demwarp.scenario", str(scene), "--quiet", "--device", "cpu", "--out", str(out)]
    p = subprocess.Popen(cmd, cwd=ROOT, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not (out / "checkpoint.h5").exists() and time.time() < deadline and p.poll() is None:
        time.sleep(0.2)
    time.sleep(0.5)
    os.kill(p.pid, signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "--resume" in err and "Traceback" not in err
    with h5py.File(out / "result.h5") as f:
        assert f["particles/grains/position/value"].shape[0] >= 1
    with h5py.File(out / "checkpoint.h5") as f:
        assert f.attrs["stage_index"] == 1 and f.attrs["stage_steps"] > 0
    r = subprocess.run([sys.executable, "-m", "demwarp.scenario", "--quiet", "--resume", str(out)],
                       cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    with h5py.File(out / "result.h5") as f:
        steps = f["observables/kinetic_energy/step"][...]
        assert np.all(np.diff(steps) > 0)  # no duplicated samples across the resume
        assert f["stages/01_run"].attrs["steps"] == 20000  # the whole stage, counted across the resume
        assert f["particles/grains/position/step"][-1] == 20020


def test_resume_continues_the_vtk_series(tmp_path, monkeypatch):
    """After --resume the VTK series goes on (no frame overwritten, times increasing) and matches the H5MD frames."""
    import xml.etree.ElementTree as ET

    scene = load_scene_text(SHORT.replace("output: {observables_every: 200}",
                                          "output: {observables_every: 200, snapshot_every: 0.01}"))
    _run_until(scene, tmp_path / "cut", monkeypatch, lambda r: r.solver.step_count >= 3000)
    run_scene(None, resume=tmp_path / "cut", quiet=True, device="cpu")
    entries = [d.attrib for d in ET.parse(tmp_path / "cut" / "vtk" / "series.pvd").getroot().iter("DataSet")
               if d.attrib["file"].startswith("grains_")]
    times = [float(e["timestep"]) for e in entries]
    files = [e["file"] for e in entries]
    assert times == sorted(times) and len(set(files)) == len(files)
    with h5py.File(tmp_path / "cut" / "result.h5") as f:
        n_frames = f["particles/settled/position/value"].shape[0] + f["particles/grains/position/value"].shape[0]
    assert len(files) == n_frames - 1  # the trim's last settled frame and first trimmed frame share a time


def test_resume_inside_impact_equals_straight_run(tmp_path, monkeypatch):
    """Stopped during the impact and resumed, the projectile series and the results equal a straight run's."""
    from demwarp.config import load_scene

    scene = load_scene(ROOT / "scenarios" / "impact.yaml",
                       ["grains.count=400", "container.diameter=0.03", "stages.settle.max_time=0.05",
                        "stages.relax.time=0.002", "stages.impact.duration=0.01", "output.vtk=false"])
    run_scene(scene, out=tmp_path / "straight", quiet=True, device="cpu")
    _run_until(scene, tmp_path / "cut", monkeypatch,
               lambda r: r.solver.projectiles.count and r.stage_steps_done() >= 500)
    run_scene(None, resume=tmp_path / "cut", quiet=True, device="cpu")
    with h5py.File(tmp_path / "straight" / "result.h5") as a, h5py.File(tmp_path / "cut" / "result.h5") as b:
        for key in ("observables/projectile/position/value", "observables/projectile/force/value",
                    "particles/grains/position/value"):
            assert np.array_equal(a[key][...], b[key][...]), key
        ra, rb = dict(a["results"].attrs), dict(b["results"].attrs)
        assert ra.keys() == rb.keys()
        for k, value in ra.items():
            assert np.array_equal(value, rb[k], equal_nan=True), k


def test_sigkill_leaves_a_readable_result(tmp_path):
    """A run killed without warning (SIGKILL: no handler runs) still leaves a result.h5 that opens, with every
    time series complete up to its last flushed sample (H5MD datasets step/time/value of equal length)."""
    scene = tmp_path / "long.yaml"
    scene.write_text(BED.replace("  - settle: {friction: 0.2, max_time: 0.4, kinetic_energy_per_grain: 2.0e-9, "
                                 "check_every: 0.01}\n  - trim: {}\n  - relax: {time: 0.005}\n",
                                 "  - run: {steps: 200000}\n")
                     .replace("output: {observables_every: 200}", "output: {observables_every: 200, snapshot_every: 0.002, "
                              "vtk: false}"))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "demwarp.scenario", str(scene), "--quiet", "--device", "cpu", "--out", str(out)]
    p = subprocess.Popen(cmd, cwd=ROOT, stderr=subprocess.DEVNULL, env={**os.environ, "HDF5_USE_FILE_LOCKING": "FALSE"})
    frames, deadline = 0, time.time() + 120
    while frames < 3 and time.time() < deadline and p.poll() is None:
        time.sleep(0.3)
        try:
            with h5py.File(out / "result.h5", "r", locking=False) as f:
                frames = f["particles/grains/position/value"].shape[0]
        except (OSError, KeyError):
            pass
    p.kill()
    p.wait(timeout=60)
    assert frames >= 3, "the run did not write frames in time"
    with h5py.File(out / "result.h5", "r") as f:
        def complete(name, obj):
            if isinstance(obj, h5py.Group) and "value" in obj and "step" in obj:
                assert obj["value"].shape[0] == obj["step"].shape[0] == obj["time"].shape[0], name
        f.visititems(complete)
        assert np.isfinite(f["particles/grains/position/value"][-1]).all()
        assert "parameters" in f and "h5md" in f


def test_sigterm_at_random_moments_resumes_to_the_straight_result(tmp_path):
    """SIGTERM at random moments (seeded) of a settle → trim → relax run: each time the result stays readable and
    the checkpoint resumes to a final state equal bit for bit to the straight run's."""
    scene = tmp_path / "short.yaml"
    scene.write_text(SHORT)
    straight = tmp_path / "straight"
    t = time.perf_counter()
    run_scene(load_scene_text(SHORT), out=straight, quiet=True, device="cpu")
    duration = time.perf_counter() - t  # (the subprocess runs as long once its result.h5 exists)
    reference = _final(straight)
    rng = np.random.default_rng(7)
    interrupted = 0
    for trial, delay in enumerate(rng.uniform(0.1, 0.7, 3) * duration):
        out = tmp_path / f"cut{trial}"
        cmd = [sys.executable, "-m", "demwarp.scenario", str(scene), "--quiet", "--device", "cpu", "--out", str(out)]
        p = subprocess.Popen(cmd, cwd=ROOT, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 120
        while not (out / "result.h5").exists() and time.time() < deadline and p.poll() is None:
            time.sleep(0.05)
        time.sleep(delay)
        if p.poll() is None:
            os.kill(p.pid, signal.SIGTERM)
        _, err = p.communicate(timeout=300)
        assert p.returncode in (0, 130), err
        with h5py.File(out / "result.h5") as f:
            assert f["particles/grains/position/value"].shape[0] >= 1
        if p.returncode == 130:
            interrupted += 1
            r = subprocess.run([sys.executable, "-m", "demwarp.scenario", "--quiet", "--resume", str(out)],
                               cwd=ROOT, capture_output=True, text=True, timeout=600)
            assert r.returncode == 0, r.stderr
        for x, y in zip(reference, _final(out)):
            assert np.array_equal(x, y), f"trial {trial} (SIGTERM after {delay:.2f} s)"
    assert interrupted >= 1  # at least one trial was really cut
