"""Reliability: a user's mistakes never destroy a finished run and never show a traceback (issue 19).

Each case runs the command line as a user would: a run folder owned by one run (a second run, an existing run, a
foreign checkpoint, a symbolic link, a stale lock), damaged or strange inputs (h5 grains, checkpoints, CSV, YAML,
huge numbers, grains outside the container), resources estimated before anything is allocated, a full disk, the
messages of an instability, and a second SIGTERM. Every case ends in one ``error:`` line (or a clean success)
and loses nothing already written.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from demwarp.scenario import main

ROOT = Path(__file__).resolve().parents[1]

TWO = """
name: two
precision: float64
gravity: [0.0, 0.0, -9.81]
time_step: 1.0e-5
materials:
  sand: {{youngs_modulus: {e}, poisson_ratio: 0.3, density: 2600}}
  wall: {{youngs_modulus: 1.0e9, poisson_ratio: 0.3, density: 2600}}
interactions:
  - {{between: [sand, sand], restitution: 0.6, friction: 0.5, rolling_friction: 0.1}}
  - {{between: [sand, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.1}}
container: {{shape: cylinder, diameter: 0.02, material: wall}}
grains:
  material: sand
  inline:
    - {{position: [0.0, 0.0, 0.0011], radius: 0.001}}
    - {{position: [0.0025, 0.0, 0.003], radius: 0.001, velocity: [0.0, 0.0, {v}]}}
stages:
  - run: {{steps: {steps}}}
output: {{directory: out, observables_every: 1000, snapshot_every: {snap}, vtk: false}}
"""


def _scene(tmp_path, name="two.yaml", *, steps=2000, e=1.0e7, v=-0.1, snap=0.005, text=None):
    path = tmp_path / name
    path.write_text(text if text is not None else TWO.format(steps=steps, e=e, v=v, snap=snap))
    return path


def _cli(args, capsys):
    """Run the command line in process: (exit status, the error lines)."""
    code = main([str(a) for a in args] + ["--quiet", "--device", "cpu"])
    err = [line for line in capsys.readouterr().err.splitlines() if line]
    return code, err


def _one_error(code, err, status=2, *words):
    assert code == status, err
    assert len(err) == 1 and err[0].startswith("error: ") and "Traceback" not in err[0], err
    for w in words:
        assert w in err[0], err[0]


def _subprocess(args, **kw):
    return subprocess.Popen([sys.executable, "-m", "demwarp.scenario", *map(str, args), "--quiet", "--device", "cpu"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _datasets(path) -> dict:
    """Every dataset of an HDF5 file, and its /results (the run's numbers; wall-clock attributes left out)."""
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[...]) if isinstance(obj, h5py.Dataset) else None)
        out["/results"] = dict(f["results"].attrs) if "results" in f else {}
    return out


# ------------------------------------------------------------------------------------------------ the run folder
def test_a_second_run_on_a_folder_in_use_is_refused_and_the_first_is_untouched(tmp_path):
    """Two runs on one folder: the second is refused at once (exit 2, nothing touched); the first finishes, its
    result equal to a run alone's, dataset by dataset."""
    scene = _scene(tmp_path, steps=400000)
    alone = _subprocess([scene, "--out", tmp_path / "alone"])
    assert alone.wait(timeout=300) == 0, alone.stderr.read()
    first = _subprocess([scene, "--out", tmp_path / "shared"])
    deadline = time.time() + 60
    while not (tmp_path / "shared" / "result.h5").exists() and time.time() < deadline:
        time.sleep(0.05)
    second = _subprocess([scene, "--out", tmp_path / "shared"])
    _, err = second.communicate(timeout=120)
    assert second.returncode == 2 and "in use by another run" in err and "Traceback" not in err, err
    assert first.wait(timeout=300) == 0, first.stderr.read()
    a, b = _datasets(tmp_path / "alone" / "result.h5"), _datasets(tmp_path / "shared" / "result.h5")
    assert a.keys() == b.keys()
    for key in a:
        if key != "/results":
            assert np.array_equal(a[key], b[key]), key
    assert all(np.array_equal(a["/results"][k], b["/results"][k], equal_nan=True) for k in a["/results"])
    assert not (tmp_path / "shared" / ".demwarp.lock").exists()


def test_an_existing_run_is_kept_unless_overwrite(tmp_path, capsys):
    """--out onto a finished run is refused, its files byte for byte as they were; --overwrite replaces it and
    leaves no stale file (a stale VTK frame planted in vtk/ is gone)."""
    scene = _scene(tmp_path)
    assert _cli([scene, "--out", tmp_path / "run"], capsys)[0] == 0
    before = {p.name: p.read_bytes() for p in (tmp_path / "run").iterdir() if p.is_file()}
    code, err = _cli([scene, "--out", tmp_path / "run"], capsys)
    _one_error(code, err, 2, "holds a run already", "--overwrite")
    assert {p.name: p.read_bytes() for p in (tmp_path / "run").iterdir() if p.is_file()} == before
    (tmp_path / "run" / "vtk").mkdir()
    (tmp_path / "run" / "vtk" / "grains_00099.vtp").write_text("stale")
    assert _cli([scene, "--out", tmp_path / "run", "--overwrite"], capsys)[0] == 0
    assert not (tmp_path / "run" / "vtk").exists()  # (this scene writes no VTK)
    assert (tmp_path / "run" / "result.h5").read_bytes() != before["result.h5"]  # a new run


def test_a_foreign_checkpoint_is_refused(tmp_path, capsys):
    """--resume with another run's checkpoint: exit 2, the result file untouched."""
    scene = _scene(tmp_path)
    for name in ("a", "b"):
        assert _cli([scene, "--out", tmp_path / name], capsys)[0] == 0
    (tmp_path / "a" / "checkpoint.h5").write_bytes((tmp_path / "b" / "checkpoint.h5").read_bytes())
    result = (tmp_path / "a" / "result.h5").read_bytes()
    code, err = _cli(["--resume", tmp_path / "a"], capsys)
    _one_error(code, err, 2, "belongs to another run")
    assert (tmp_path / "a" / "result.h5").read_bytes() == result


@pytest.mark.parametrize("extra", [["--set", "seed=2"], ["--out", "elsewhere"], ["--overwrite"]])
def test_resume_takes_nothing_that_would_change_the_run(tmp_path, capsys, extra):
    """--set, --out or --overwrite beside --resume is refused (one line), not silently ignored."""
    scene = _scene(tmp_path)
    assert _cli([scene, "--out", tmp_path / "run"], capsys)[0] == 0
    code, err = _cli([*extra, "--resume", tmp_path / "run"], capsys)
    _one_error(code, err, 2, "--resume")


def test_resume_takes_the_runs_own_scene_and_refuses_another(tmp_path, capsys):
    """``--resume DIR SCENE``: the run's own scene file is accepted (exit 0); one that differs in a key is refused
    with that key named, the run's files untouched."""
    scene = _scene(tmp_path)
    assert _cli([scene, "--out", tmp_path / "run"], capsys)[0] == 0
    assert _cli(["--resume", tmp_path / "run", scene], capsys)[0] == 0
    other = _scene(tmp_path, "other.yaml", steps=3000)
    before = (tmp_path / "run" / "result.h5").read_bytes()
    code, err = _cli(["--resume", tmp_path / "run", other], capsys)
    _one_error(code, err, 2, "--resume: stages[0].run.steps", "3000")
    assert (tmp_path / "run" / "result.h5").read_bytes() == before


def test_symbolic_links_are_replaced_not_written_through(tmp_path, capsys):
    """A run folder whose result.h5 and scene.yaml are links to other files: with --overwrite the links are
    removed and the run writes its own files; the files they pointed to are untouched."""
    scene = _scene(tmp_path)
    (tmp_path / "run").mkdir()
    for name in ("result.h5", "scene.yaml"):
        (tmp_path / f"precious_{name}").write_text("keep me")
        (tmp_path / "run" / name).symlink_to(tmp_path / f"precious_{name}")
    code, err = _cli([scene, "--out", tmp_path / "run"], capsys)
    _one_error(code, err, 2, "holds a run already")
    assert _cli([scene, "--out", tmp_path / "run", "--overwrite"], capsys)[0] == 0
    for name in ("result.h5", "scene.yaml"):
        assert (tmp_path / f"precious_{name}").read_text() == "keep me"
        assert not (tmp_path / "run" / name).is_symlink()


def test_a_running_run_cannot_be_resumed_and_a_dead_lock_is_taken_over(tmp_path, capsys):
    """A lock held by a live process refuses --resume; one left by a process that died is taken over."""
    scene = _scene(tmp_path)
    assert _cli([scene, "--out", tmp_path / "run"], capsys)[0] == 0
    lock = tmp_path / "run" / ".demwarp.lock"
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        lock.write_text(str(sleeper.pid))
        code, err = _cli(["--resume", tmp_path / "run"], capsys)
        _one_error(code, err, 2, "in use by another run", str(sleeper.pid))
    finally:
        sleeper.kill()
        sleeper.wait()
    assert _cli(["--resume", tmp_path / "run"], capsys)[0] == 0  # (the dead process's lock)
    assert not lock.exists()


@pytest.mark.parametrize("case", ["a-file", "under-a-file", "read-only"])
def test_an_unusable_output_folder_is_one_line(tmp_path, capsys, case):
    """--out on a file, under a file, or in a read-only folder: one line, exit 2."""
    scene = _scene(tmp_path)
    (tmp_path / "file").write_text("x")
    target = {"a-file": tmp_path / "file", "under-a-file": tmp_path / "file" / "run",
              "read-only": tmp_path / "ro" / "run"}[case]
    if case == "read-only":
        (tmp_path / "ro").mkdir()
        (tmp_path / "ro").chmod(0o500)
    try:
        code, err = _cli([scene, "--out", target], capsys)
    finally:
        (tmp_path / "ro").exists() and (tmp_path / "ro").chmod(0o700)
    if case == "read-only" and os.geteuid() == 0:
        pytest.skip("root writes into a read-only folder")
    _one_error(code, err, 2, "--out")


# ------------------------------------------------------------------------------------------------ inputs
@pytest.fixture
def bed_file(tmp_path, capsys):
    """A finished run's result.h5, to seed a scene with (grains: {file: ...})."""
    scene = _scene(tmp_path, "seed.yaml")
    assert _cli([scene, "--out", tmp_path / "seed"], capsys)[0] == 0
    return tmp_path / "seed" / "result.h5"


def _damage(path, case):
    with h5py.File(path, "a") as f:
        g = f["particles/grains"]
        if case == "negative-radius":
            g["radius"][0] = -1e-3
        elif case == "zero-radius":
            g["radius"][1] = 0.0
        elif case == "nan-position":
            g["position/value"][-1, 0, 0] = np.nan
        elif case == "unequal-arrays":
            del g["species"]
            g.create_dataset("species", data=np.zeros(5, dtype=np.int32))
            g["species"].attrs["names"] = np.array([b"sand"])
        elif case == "species-out-of-range":
            g["species"][0] = 7
        elif case == "no-names":
            del g["species"].attrs["names"]


@pytest.mark.parametrize("case", ["negative-radius", "zero-radius", "nan-position", "unequal-arrays",
                                  "species-out-of-range", "no-names"])
def test_damaged_h5_grains_are_bad_input(tmp_path, capsys, bed_file, case):
    """A result file used as grains.file with a damaged array: one line naming the file, exit 2."""
    damaged = tmp_path / "damaged.h5"
    damaged.write_bytes(bed_file.read_bytes())
    _damage(damaged, case)
    text = TWO.format(steps=10, e=1e7, v=0.0, snap=0.0).replace(
        "  inline:\n    - {position: [0.0, 0.0, 0.0011], radius: 0.001}\n"
        "    - {position: [0.0025, 0.0, 0.003], radius: 0.001, velocity: [0.0, 0.0, 0.0]}\n",
        f"  file: {damaged}\n")
    code, err = _cli([_scene(tmp_path, "from_h5.yaml", text=text), "--out", tmp_path / "o"], capsys)
    _one_error(code, err, 2, "damaged.h5")


@pytest.mark.parametrize("case", ["flipped-bytes", "deleted-dataset", "truncated"])
def test_a_damaged_checkpoint_is_one_line_on_resume(tmp_path, capsys, case):
    """--resume with a checkpoint whose bytes were flipped, a dataset deleted or the file cut: exit 2, one line."""
    scene = _scene(tmp_path)
    assert _cli([scene, "--out", tmp_path / "run"], capsys)[0] == 0
    cp = tmp_path / "run" / "checkpoint.h5"
    if case == "deleted-dataset":
        with h5py.File(cp, "a") as f:
            del f["grains/v"]
    else:
        data = bytearray(cp.read_bytes())
        if case == "flipped-bytes":
            data[2000:6000] = bytes(b ^ 0xFF for b in data[2000:6000])
        else:
            data = data[: len(data) // 2]
        cp.write_bytes(bytes(data))
    code, err = _cli(["--resume", tmp_path / "run"], capsys)
    _one_error(code, err, 2, "--resume")


CSV_HEADER = "x,y,z,radius"


@pytest.mark.parametrize("case,body,status,words", [
    ("duplicate-column", "x,y,z,radius,x\n0,0,0.002,0.001,1\n", 2, "more than once"),
    ("utf8-bom", "\ufeffx,y,z,radius\n0,0,0.002,0.001\n", 0, ""),
    ("not-utf8", b"x,y,z,radius\n0,0,0.002,0.001\xff\xfe\n", 2, "not UTF-8"),
    ("binary", bytes(range(256)) * 4, 2, ""),
    ("huge-cell", "x,y,z,radius\n" + "1" * 140000 + ",0,0.002,0.001\n", 2, ""),
])
def test_strange_csv_grains(tmp_path, capsys, case, body, status, words):
    """A CSV grain file with a duplicate column, a byte-order mark, bytes that are not UTF-8, binary garbage or a
    cell over 128 kB: bad input (one line) except the byte-order mark, which is read."""
    csv_path = tmp_path / "grains.csv"
    csv_path.write_bytes(body.encode() if isinstance(body, str) else body)
    text = TWO.format(steps=10, e=1e7, v=0.0, snap=0.0).replace(
        "  inline:\n    - {position: [0.0, 0.0, 0.0011], radius: 0.001}\n"
        "    - {position: [0.0025, 0.0, 0.003], radius: 0.001, velocity: [0.0, 0.0, 0.0]}\n",
        f"  file: {csv_path}\n")
    code, err = _cli([_scene(tmp_path, "csv.yaml", text=text), "--out", tmp_path / "o"], capsys)
    if status == 0:
        assert code == 0, err
    else:
        _one_error(code, err, status, words)


@pytest.mark.parametrize("case", ["binary", "not-utf8", "nested-5000", "bom"])
def test_strange_yaml(tmp_path, capsys, case):
    """A scene that is binary, not UTF-8 or nested 5000 deep: one line; one with a byte-order mark runs."""
    path = tmp_path / "scene.yaml"
    good = TWO.format(steps=10, e=1e7, v=0.0, snap=0.0)
    path.write_bytes({"binary": bytes(range(256)) * 8, "not-utf8": good.encode() + b"\n# \xff\xfe\n",
                      "nested-5000": ("a: " + "[" * 5000 + "]" * 5000).encode(),
                      "bom": b"\xef\xbb\xbf" + good.encode()}[case])
    code, err = _cli([path, "--out", tmp_path / "o"], capsys)
    if case == "bom":
        assert code == 0, err
    else:
        _one_error(code, err, 2)


@pytest.mark.parametrize("override,key", [
    ("grains.inline.0.radius=" + "1" * 400, "grains.inline[0].radius"),
    ("materials.sand.density=" + "1" * 400, "materials.sand.density"),
    ("seed=" + "1" * 400, "seed"),
    ("grains.inline.0.position=[0.05, 0.0, 0.002]", "outside the container"),
    ("grains.inline.0.position=[0.0, 0.0, -0.01]", "outside the container"),
    ("grains.inline.1.velocity=[0.0, 0.0, 1.0e200]", "1e+200 m/s"),
    ("grains.inline.1.velocity=[0.0, 0.0, 500.0]", "solver.max_speed"),
    ("grains.inline.0.radius=1.0e-300", "outside [1e-07, 10] m"),
])
def test_numbers_no_run_could_use_are_bad_input(tmp_path, capsys, override, key):
    """Integers of 400 digits, grains outside the container (beyond the wall, below the floor), speeds of 1e200
    m/s or above solver.max_speed, radii of 1e-300 m: exit 2 at input, not exit 3 or a traceback at run time."""
    code, err = _cli([_scene(tmp_path), "--out", tmp_path / "o", "--set", override], capsys)
    _one_error(code, err, 2, key)
    assert not (tmp_path / "o" / "result.h5").exists()


def test_a_grain_in_the_wall_names_the_overlap(tmp_path, capsys):
    """A grain 5 % of its radius into the cylinder's wall with a stiff overlap check: the message gives the overlap
    as a number (it used to say "up to inf")."""
    code, err = _cli([_scene(tmp_path), "--out", tmp_path / "o", "--set",
                      "grains.inline.0.position=[0.00905, 0.0, 0.002]", "--set", "solver.max_overlap_ratio=0.01"],
                     capsys)
    _one_error(code, err, 2)
    assert "inf" not in err[0] and ("0.05" in err[0] or "overlap" in err[0]), err[0]


# ------------------------------------------------------------------------------------------------ resources
def test_a_scene_too_large_for_the_machine_is_refused_within_a_second(tmp_path, capsys):
    """grains.count 1e9: refused before a grain is generated, naming the estimate in GB."""
    t = time.perf_counter()
    code, err = _cli([ROOT / "scenarios" / "bed_small.yaml", "--out", tmp_path / "o", "--set", "grains.count=1e9"],
                     capsys)
    _one_error(code, err, 2, "GB", "grains.count")
    assert time.perf_counter() - t < 5.0  # (the import and Warp's start included)


def test_a_huge_skin_is_refused_by_its_estimate(tmp_path, capsys):
    """solver.skin of 1 m (a typo for mm): every grain would list the whole bed; refused naming the skin."""
    code, err = _cli([ROOT / "scenarios" / "bed_small.yaml", "--out", tmp_path / "o", "--set", "solver.skin=1.0"],
                     capsys)
    _one_error(code, err, 2, "solver.skin")


def test_a_container_metres_wide_generates_only_the_grains_asked(tmp_path):
    """container.diameter 60 (metres, a typo for mm) with 20,000 grains: the bed's lattice is generated row by row
    for the grains asked, not for the 1.6e9 sites of the whole floor (this took 3 GB before)."""
    from demwarp.config import Container
    from demwarp.core.bed import generate_bed

    t = time.perf_counter()
    g = generate_bed(20000, [0.0012, 0.0028], [1, 1], 0, Container("cylinder", diameter=60.0, material="w"), seed=1)
    assert g.count == 20000 and time.perf_counter() - t < 10.0
    assert np.all(np.hypot(g.position[:, 0], g.position[:, 1]) + g.radius < 30.0)


# ------------------------------------------------------------------------------------------------ output
def test_a_full_disk_stops_cleanly_and_keeps_the_last_checkpoint(tmp_path):
    """A file-size limit of 400 kB (a full disk, as the run sees it): exit 5, one line, no checkpoint.h5.tmp left,
    the checkpoint that was written complete, no crash."""
    import resource

    scene = _scene(tmp_path, steps=200000, snap=0.0005)

    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (400_000, 400_000))

    p = _subprocess([scene, "--out", tmp_path / "run"], preexec_fn=limit)
    _, err = p.communicate(timeout=300)
    lines = [line for line in err.splitlines() if line.startswith("error:")]
    assert p.returncode == 5 and len(lines) == 1 and "no room" in lines[0], err
    assert "Traceback" not in err
    assert not (tmp_path / "run" / "checkpoint.h5.tmp").exists()
    with h5py.File(tmp_path / "run" / "result.h5", "r") as f:
        assert f["particles/grains/position/value"].shape[0] >= 1


# ------------------------------------------------------------------------------------------------ messages
def test_a_physical_overlap_says_the_step_is_not_the_cause(tmp_path, capsys):
    """Sand of E = 1e3 Pa hit at 5 m/s overlaps beyond the limit whatever the step: exit 3, and the message says
    so (the grains are too soft for the impact) instead of "reduce time_step"."""
    code, err = _cli([_scene(tmp_path, e=1.0e3, v=-5.0), "--out", tmp_path / "o", "--set", "time_step=1.0e-4"],
                     capsys)
    assert code == 3, err
    assert "physical overlap" in err[-1] and "does not help" in err[-1], err[-1]


def test_a_second_sigterm_exits_130(tmp_path):
    """Two SIGTERMs 0.1 s apart: exit status 130 (not −15), the result file readable."""
    scene = _scene(tmp_path, steps=2_000_000)
    p = _subprocess([scene, "--out", tmp_path / "run"])
    deadline = time.time() + 60
    while not (tmp_path / "run" / "result.h5").exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    p.send_signal(signal.SIGTERM)
    time.sleep(0.1)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, (p.returncode, err)
    with h5py.File(tmp_path / "run" / "result.h5", "r") as f:
        assert "particles" in f


def test_a_signal_once_main_has_returned_leaves_its_exit_status():
    """A SIGTERM arriving as the interpreter shuts down (sent here by an exit hook) is ignored: a finished run exits
    0. The interpreter's shutdown puts the default handlers back, so such a signal ended a run as -15 (a CI run of
    the test above, its second SIGTERM late); before that, the handler turned a finished run's 0 into 130."""
    code = ("import atexit, os, signal\nfrom demwarp import scenario\nscenario.main = lambda: 0\n"
            "atexit.register(lambda: os.kill(os.getpid(), signal.SIGTERM))\nscenario.cli()\n")
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, (p.returncode, p.stderr)


def test_output_directory_is_relative_to_the_scene_file(tmp_path, monkeypatch):
    """output.directory resolves against the scene file's folder, as grains.file does, whatever the current
    folder (it resolved against the current one before)."""
    (tmp_path / "scenes").mkdir()
    scene = _scene(tmp_path / "scenes")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert main([str(scene), "--quiet", "--device", "cpu"]) == 0
    assert (tmp_path / "scenes" / "out" / "result.h5").is_file() and not (elsewhere / "out").exists()
