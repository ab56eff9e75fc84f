"""Parameter sweeps on Dask (docs/design.md §10).

    python -m demwarp.sweep SWEEP.yaml [--scheduler local|serial|ADDRESS] [--workers N] [--gpus all|N|LIST]
                                       [--out DIR] [--max-time SECONDS] [--skip-done TABLE.csv]

A sweep file names a base scene and the overrides to vary, in ``--set`` syntax::

    base: ../impact.yaml              # the base scene (relative to this file)
    out: runs/sweep-morphology        # where the runs go, relative to this file (--out wins)
    device: auto                      # each run's --device (cuda: one Dask worker per GPU)
    gpus: all                         # cuda: the GPUs to use (all, a count, or a list such as "0,2"; --gpus wins)
    impact_keys: [stages.impact, stages.relax]   # keys that do not change the bed (prefixes)
    set:                              # overrides of every run (before its own)
      stages.impact.duration: 0.1
    grid:                             # every combination...
      stages.impact.projectile.drop_height: [0.075, 0.25, 0.5, 1.0]
      stages.settle.friction: [0.52, 0.1, 0.0]
    runs:                             # ...and/or listed runs (each a mapping of overrides)
      - {stages.impact.projectile.spin: "{ratio: 1.0, axis: [0, 1, 0]}"}

The base scene's stages are split at its first ``relax`` or ``impact`` (a scene with neither, a heap, is one run
whole): the stages before (settle, trim) make the bed, computed once per distinct set of bed overrides (every override whose key is not under an
``impact_keys`` prefix); each impact then starts from that bed's checkpoint (``grains: {file: …}``) and runs the
remaining stages. Every run is ``python -m demwarp.scenario`` in a subprocess of a Dask task: a crash, a bad
override or an instability fails that run alone (its one-line error goes to the table) and the others go on.

Output under ``out``: ``beds/bed-<hash>/``, ``runs/run-<hash>/`` (each with ``result.h5``, ``overrides.json``
and ``done.json`` once finished), and ``table.csv`` / ``table.h5``: one row per run with its overrides
(``set:<key>`` columns), status, error and ``/results``, rewritten as runs finish. A sweep run again skips what
is done (an interrupted sweep resumes). Progress lines give the done / running / failed counts; the Dask
dashboard address is printed at the start.

With ``device: cuda`` the local cluster has one worker per GPU (``--gpus``; :mod:`demwarp.gpu_cluster`): each
worker's process sees its GPU alone and offers one ``GPU`` resource, each run asks for one, so every GPU runs one
simulation at a time. A worker lost mid-run (its process killed, its node gone) has its run sent SIGTERM, which
checkpoints it, and Dask gives the run to another worker, which resumes it from that checkpoint.

``--scheduler serial`` runs the beds, then the impacts, one after another in this process, without Dask (a machine
without ``distributed``, or one GPU). With ``--max-time`` it starts no run after that many seconds and stops the
one that would run past them with SIGTERM (its checkpoint is kept: the next call resumes it), so a sweep can go
on in slots of fixed length. ``--skip-done TABLE.csv`` leaves out the runs that a table of an earlier sweep (this
sweep's ``table.csv``, or a table gathered from several) lists as ok, by run id (a digest of the overrides), so
their beds are not computed again either: a sweep whose output directory is gone goes on from its table.
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import itertools
import json
import logging
import os
import pathlib
import subprocess
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from .errors import ConfigError
from .gpu_cluster import choose_gpus, gpu_cluster, gpu_count, task_resources, visible_gpus, worker_device

log = logging.getLogger(__name__)

SWEEP_KEYS = ("base", "out", "device", "impact_keys", "set", "grid", "runs", "name", "workers", "gpus")


@dataclass
class Sweep:
    """A parsed sweep file (see the module docstring)."""

    source: pathlib.Path
    base: pathlib.Path
    out: pathlib.Path
    device: str = "auto"
    impact_keys: tuple = ("stages.impact", "stages.relax")
    runs: list = field(default_factory=list)  # list of dicts {key: value-as-YAML-text}
    workers: int | None = None
    gpus: str | None = None  # cuda: "all", a count or a list of GPUs (see demwarp.gpu_cluster.choose_gpus)


def _text(value) -> str:
    """An override value in --set syntax (YAML text)."""
    return value if isinstance(value, str) else json.dumps(value)


def load_sweep(path, out=None) -> Sweep:
    """Read and check a sweep file; one ConfigError line per problem."""
    from .config import load_yaml

    path = pathlib.Path(path)
    if not path.exists():
        raise ConfigError([("", f"sweep file {path} does not exist")])
    raw = load_yaml(path.read_text(), str(path))
    where = str(path)
    if not isinstance(raw, dict):
        raise ConfigError([(where, "a sweep file is a mapping with base, grid and/or runs")])
    unknown = [k for k in raw if k not in SWEEP_KEYS]
    if unknown:
        raise ConfigError([(f"{where}: {unknown[0]}", f"unknown key; known keys: {', '.join(SWEEP_KEYS)}")])
    if "base" not in raw:
        raise ConfigError([(f"{where}: base", "required key is missing (the base scene file)")])
    base = (path.parent / str(raw["base"])).resolve()
    if not base.exists():
        raise ConfigError([(f"{where}: base", f"scene file {base} does not exist")])
    grid = raw.get("grid") or {}
    if not isinstance(grid, dict) or any(not isinstance(v, list) or not v for v in grid.values()):
        raise ConfigError([(f"{where}: grid", "must map each key to a non-empty list of values")])
    listed = raw.get("runs") or []
    if not isinstance(listed, list) or any(not isinstance(r, dict) for r in listed):
        raise ConfigError([(f"{where}: runs", "must be a list of mappings of overrides")])
    common = raw.get("set") or {}
    if not isinstance(common, dict):
        raise ConfigError([(f"{where}: set", "must map keys to values (the overrides of every run)")])
    keys = list(grid)
    combos = [dict(zip(keys, (_text(v) for v in values))) for values in itertools.product(*grid.values())]
    runs = (combos if grid else []) + [{k: _text(v) for k, v in r.items()} for r in listed]
    runs = runs or [{}]
    runs = [{**{k: _text(v) for k, v in common.items()}, **r} for r in runs]
    # (``out`` relative to the sweep file's folder, as every path of a scene or sweep file; --out to the current one)
    out_dir = pathlib.Path(out) if out else path.parent / str(raw.get("out", f"runs/sweep-{path.stem}"))
    impact_keys = tuple(raw.get("impact_keys", ("stages.impact", "stages.relax")))
    return Sweep(source=path, base=base, out=out_dir, device=str(raw.get("device", "auto")),
                 impact_keys=impact_keys, runs=runs, workers=raw.get("workers"),
                 gpus=None if raw.get("gpus") is None else str(raw["gpus"]))


def _digest(obj) -> str:
    return hashlib.sha1(json.dumps(obj, sort_keys=True).encode()).hexdigest()[:10]


def plan(sweep: Sweep):
    """Validate every run's scene and split it into (bed, impact) jobs.

    Returns (beds: {bed_id: job}, impacts: [job]); a job is a dict with its scene dict, out dir and overrides.
    Every run's scene is validated here: a bad override fails that run at once (status "invalid").
    """
    from .config import apply_override, load_yaml, validate

    base_text = sweep.base.read_text()
    beds, impacts = {}, []
    for overrides in sweep.runs:
        run_id = "run-" + _digest(overrides)
        job = {"id": run_id, "overrides": overrides, "dir": str(sweep.out / "runs" / run_id)}
        raw = load_yaml(base_text, str(sweep.base))
        try:
            for key, value in overrides.items():
                apply_override(raw, f"{key}={value}")
            validate(copy.deepcopy(raw), source=str(sweep.base), base_dir=str(sweep.base.parent))
        except ConfigError as exc:
            job.update(status="invalid", error=exc.lines()[0])
            impacts.append(job)
            continue
        stages = raw["stages"]
        kinds = [next(iter(s)) for s in stages]
        split = next((k for k, kind in enumerate(kinds) if kind in ("relax", "impact")), 0)  # (none: one scene)
        bed_over = {k: v for k, v in overrides.items() if not any(k == p or k.startswith(p + ".")
                                                                  for p in sweep.impact_keys)}
        if split == 0:  # nothing to share: the run is one scene
            job["scene"] = _plain(raw, sweep.base.parent)
            impacts.append(job)
            continue
        bed_raw = load_yaml(base_text, str(sweep.base))
        for key, value in bed_over.items():
            apply_override(bed_raw, f"{key}={value}")
        bed_raw["stages"] = bed_raw["stages"][:split]
        bed_raw["name"] = f"{raw.get('name', 'scene')}-bed"
        bed_id = "bed-" + _digest(bed_over)
        bed_dir = sweep.out / "beds" / bed_id
        beds.setdefault(bed_id, {"id": bed_id, "overrides": bed_over, "dir": str(bed_dir),
                                 "scene": _plain(bed_raw, sweep.base.parent)})
        raw["stages"] = stages[split:]
        raw["grains"] = {"file": str((bed_dir / "checkpoint.h5").resolve())}
        job.update(bed=bed_id, scene=_plain(raw, sweep.base.parent))
        impacts.append(job)
    return beds, impacts


def _plain(raw, base_dir):
    """A raw scene tree as plain YAML-dumpable data, with relative grain files made absolute."""
    data = json.loads(json.dumps(raw, default=lambda o: o if not hasattr(o, "items") else dict(o)))
    grains = data.get("grains") or {}
    if isinstance(grains, dict) and "file" in grains and not os.path.isabs(str(grains["file"])):
        grains["file"] = str((pathlib.Path(base_dir) / grains["file"]).resolve())
    return data


#: run before a run's command (``python -c``): have Linux send it SIGTERM when the thread that started it dies
#: (prctl's PR_SET_PDEATHSIG, kept over the exec), then exec the command; exits 1 if that parent is already gone
_TERM_WITH_PARENT = (
    "import ctypes, ctypes.util, os, signal, sys\n"
    "try:\n"
    "    ctypes.CDLL(ctypes.util.find_library('c') or 'libc.so.6').prctl(1, int(signal.SIGTERM))\n"
    "except (OSError, AttributeError):\n"
    "    pass\n"
    "if os.getppid() != int(sys.argv[1]):\n"
    "    sys.exit(1)\n"
    "os.execv(sys.argv[2], sys.argv[2:])\n"
)


def _term_with_parent(cmd: list) -> list:
    """``cmd`` run so that it gets SIGTERM when this process (a Dask worker) dies: a lost worker's run then
    checkpoints and stops instead of running on beside its retry (Linux; elsewhere the command runs as it is)."""
    if not sys.platform.startswith("linux"):
        return cmd
    return [sys.executable, "-c", _TERM_WITH_PARENT, str(os.getpid()), *cmd]


def run_job(job: dict, device: str, after=None, timeout=None) -> dict:
    """Run one scene in a subprocess (a Dask task): writes scene.yaml, overrides.json and, on success, done.json.
    Returns the job's outcome: status ok / failed / interrupted / skipped, the error line, the wall time (of every
    part of a resumed run). ``after`` is the outcome of the bed this run starts from (a failed bed fails the run).
    After ``timeout`` seconds the run gets SIGTERM: it checkpoints, stops, and is "interrupted" (the next call resumes it).

    The run holds a lock on its folder (``.running``, passed down to the scene's process) from start to exit, and
    gets SIGTERM if this process dies: a retry of a lost worker's run waits for that run to checkpoint and stop,
    then resumes it."""
    import fcntl

    import yaml

    out = pathlib.Path(job["dir"])
    if (out / "done.json").exists():
        return {**json.loads((out / "done.json").read_text()), "skipped": True}
    if after is not None and after.get("status") != "ok":
        return {"id": job["id"], "status": "failed", "error": f"its bed {after['id']} failed: {after.get('error')}"}
    out.mkdir(parents=True, exist_ok=True)
    scene_path = out / "scene_in.yaml"
    scene_path.write_text(yaml.safe_dump(job["scene"], sort_keys=False))
    (out / "overrides.json").write_text(json.dumps(job["overrides"], indent=1))
    t = time.perf_counter()
    spent, before = out / "wall_spent.json", 0.0  # (the wall time of an interrupted run's parts before this one)
    run_device = worker_device(device)
    with open(out / ".running", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # (an earlier attempt's run, a lost worker's, may still be checkpointing)
        # (the sweep owns its run folders: a run that failed before is replaced, an interrupted one continued)
        cmd = [sys.executable, "-m", "demwarp.scenario", str(scene_path), "--quiet", "--out", str(out),
               "--overwrite", "--device", run_device]
        if (out / "checkpoint.h5").exists() and (out / "result.h5").exists():  # an interrupted run: continue it
            cmd = [sys.executable, "-m", "demwarp.scenario", "--quiet", "--resume", str(out), "--device", run_device]
            before = json.loads(spent.read_text())["wall_s"] if spent.exists() else 0.0  # (read under the lock)
        proc = subprocess.Popen(_term_with_parent(cmd), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                pass_fds=(lock.fileno(),))
        try:
            stdout, stderr = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.terminate()  # SIGTERM: the scene checkpoints at the end of its step block
            stdout, stderr = proc.communicate()
            wall = before + time.perf_counter() - t
            spent.write_text(json.dumps({"wall_s": wall}))
            return {"id": job["id"], "status": "interrupted", "error": "stopped at --max-time (resumable)", "wall_s": wall}
    p = subprocess.CompletedProcess(cmd, proc.returncode, stdout, stderr)
    wall = before + time.perf_counter() - t
    if p.returncode != 0:
        lines = [ln for ln in p.stderr.strip().splitlines() if ln.startswith("error:")] or \
            p.stderr.strip().splitlines()[-1:] or [f"exit status {p.returncode}"]
        return {"id": job["id"], "status": "failed", "error": lines[-1], "exit_status": p.returncode, "wall_s": wall}
    outcome = {"id": job["id"], "status": "ok", "error": "", "wall_s": wall, "device": run_device,
               "date": time.strftime("%Y-%m-%d")}
    (out / "done.json").write_text(json.dumps(outcome))
    return outcome


def with_measures(outcome: dict, job) -> dict:
    """A finished run's outcome with its ``measures`` (:func:`demwarp.results.run_row`, read once from its file); a
    result this code cannot read (newer code's, or damaged) leaves the run done, the cause in its error column."""
    from .errors import DemwarpError
    from .results import open_result, run_row

    try:
        with open_result(pathlib.Path(job["dir"]) / "result.h5") as r:
            row = run_row(r)
    except FileNotFoundError:
        return {**outcome, "measures": {}}
    except (DemwarpError, OSError, KeyError, ValueError) as exc:
        return {**outcome, "error": f"its result.h5 could not be read here ({type(exc).__name__}: {exc})"}
    return {**outcome, "measures": {k: v for k, v in row.items() if k not in ("run", "name")}}


def write_table(sweep: Sweep, impacts, outcomes):
    """``table.csv`` and ``table.h5``: one row per run (overrides, status, error, wall time, and the
    ``measures`` its outcome carries once it finished)."""
    import csv

    import h5py

    rows = []
    for job in impacts:
        o = outcomes.get(job["id"], {"status": job.get("status", "pending"), "error": job.get("error", "")})
        row = {"run": job["id"], "bed": job.get("bed", ""), "status": o.get("status"), "error": o.get("error", ""),
               "wall_s": o.get("wall_s", np.nan), "device": o.get("device", ""), "date": o.get("date", "")}
        row.update({f"set:{k}": v for k, v in job["overrides"].items()})
        row.update(o.get("measures", {}))
        rows.append(row)
    keys = []
    for row in rows:
        keys += [k for k in row if k not in keys]
    sweep.out.mkdir(parents=True, exist_ok=True)
    tmp = sweep.out / "table.csv.tmp"
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for row in rows:
            w.writerow({k: row.get(k, "") for k in keys})
    tmp.replace(sweep.out / "table.csv")
    tmp = sweep.out / "table.h5.tmp"
    with h5py.File(tmp, "w") as f:
        for k in keys:
            col = [row.get(k, np.nan) for row in rows]
            if all(isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool) for v in col):
                f.create_dataset(k, data=np.asarray(col, dtype=np.float64))
            else:
                f.create_dataset(k, data=np.array(["" if v is None or (isinstance(v, float) and np.isnan(v)) else
                                                   str(v) for v in col], dtype=h5py.string_dtype()))
    tmp.replace(sweep.out / "table.h5")
    return rows


def client_for(scheduler: str, workers: int | None, device: str, gpus=None):
    """A Dask client: a new local cluster or an existing scheduler at ``scheduler`` (an address such as
    tcp://host:8786). The local cluster has, for cuda, one worker per GPU of ``gpus`` (:func:`choose_gpus`: "all",
    a count, a list; None: ``workers`` GPUs, or all), each seeing that GPU alone (:func:`gpu_cluster`); else
    ``workers`` processes (None: one per CPU core)."""
    from distributed import Client, LocalCluster

    if scheduler != "local":
        return Client(scheduler)

    def quiet():  # the in-process scheduler's INFO lines
        for name in list(logging.root.manager.loggerDict):
            if name.startswith("distributed"):
                logging.getLogger(name).setLevel(logging.WARNING)

    quiet()
    if device.startswith("cuda"):
        chosen = choose_gpus(gpus if gpus is not None else workers, visible_gpus())
        client = Client(gpu_cluster(chosen))
        client.wait_for_workers(len(chosen))  # (so that the runs see the workers' GPU resources)
    else:
        client = Client(LocalCluster(n_workers=workers or max(1, (os.cpu_count() or 1)), threads_per_worker=1,
                                     processes=True, dashboard_address=":0", silence_logs=logging.WARNING))
    quiet()
    return client


def done_runs(table_path) -> set:
    """The ids of the runs a sweep table (``table.csv``, or one gathered from several) lists as ok."""
    import csv

    path = pathlib.Path(table_path)
    if not path.is_file():
        raise ConfigError([("--skip-done", f"no table at {path}")])
    with open(path, newline="") as fh:
        return {row["run"] for row in csv.DictReader(fh) if row.get("status") == "ok" and row.get("run")}


def run_sweep(sweep: Sweep, *, scheduler="local", workers=None, gpus=None, quiet=False, max_time=None,
              skip=()) -> list:
    """Plan the sweep, run the beds then the impacts (on Dask, or one after another with ``scheduler="serial"``,
    for at most ``max_time`` seconds), keep the table up to date; returns its rows. Runs whose id is in ``skip``
    are left out (done in an earlier sweep). ``gpus`` (None: the sweep's ``gpus``) picks the local cluster's GPUs
    for cuda (:func:`client_for`)."""
    beds, impacts = plan(sweep)
    if skip:
        impacts = [j for j in impacts if j["id"] not in skip]
        needed = {j.get("bed") for j in impacts}
        beds = {k: v for k, v in beds.items() if k in needed}
    device = sweep.device
    if device in ("cuda", "auto"):
        device = "cuda" if gpu_count() else "cpu"
    outcomes = {j["id"]: {"status": "invalid", "error": j["error"]} for j in impacts if j.get("status") == "invalid"}
    write_table(sweep, impacts, outcomes)
    todo = [j for j in impacts if j.get("status") != "invalid"]
    say = (lambda *a: None) if quiet else (lambda msg: print(msg, flush=True))
    if scheduler == "serial":
        return _run_serial(sweep, beds, impacts, todo, outcomes, device, max_time, say)
    try:
        from distributed import as_completed
    except ImportError:
        raise ConfigError([("--scheduler", ("Dask's distributed is not installed here: pip install "
                                           "'dask[distributed]', or run with --scheduler serial"))]) from None
    with client_for(scheduler, workers or sweep.workers, device, gpus if gpus is not None else sweep.gpus) as client:
        resources = task_resources(client)  # (one GPU per run where the workers offer GPUs)
        say(f"demwarp sweep: {len(beds)} bed(s), {len(todo)} impact run(s) ({len(outcomes)} invalid); "
            f"{len(client.scheduler_info().get('workers', {}))} worker(s)"
            f"{', one GPU each' if resources else ''}; dashboard {client.dashboard_link}")
        bed_futures = {bid: client.submit(run_job, job, device, key=f"{bid}", pure=False, resources=resources)
                       for bid, job in beds.items()}
        futures = {}
        jobs = {job["id"]: job for job in todo}
        for job in todo:
            after = bed_futures.get(job.get("bed"))
            futures[client.submit(run_job, job, device, after, key=job["id"], pure=False,
                                  resources=resources)] = job["id"]
        done = failed = 0
        for fut in as_completed(list(futures)):
            try:
                o = fut.result()
            except Exception as exc:  # noqa: BLE001  (a worker lost: report the run, go on)
                o = {"id": futures[fut], "status": "failed", "error": f"{type(exc).__name__}: {exc}"}
            if o["status"] == "ok":
                o = with_measures(o, jobs[futures[fut]])
            outcomes[futures[fut]] = o
            done += o["status"] == "ok"
            failed += o["status"] != "ok"
            write_table(sweep, impacts, outcomes)
            running = len(futures) - done - failed
            say(f"  {o['id']}: {o['status']}{' (already done)' if o.get('skipped') else ''}"
                f"{' — ' + o['error'] if o.get('error') else ''}   [done {done}, running {running}, "
                f"failed {failed + len([1 for v in outcomes.values() if v['status'] == 'invalid'])}]")
    rows = write_table(sweep, impacts, outcomes)
    say(f"table: {sweep.out / 'table.csv'}")
    return rows


def _run_serial(sweep, beds, impacts, todo, outcomes, device, max_time, say) -> list:
    """The beds, then the impacts, one after another (``--scheduler serial``), within ``max_time`` seconds."""
    t0 = time.perf_counter()
    say(f"demwarp sweep: {len(beds)} bed(s), {len(todo)} impact run(s) ({len(outcomes)} invalid), one at a time"
        + (f", for at most {max_time:g} s" if max_time is not None else ""))

    def left():
        return None if max_time is None else max_time - (time.perf_counter() - t0)

    bed_outcomes = {}
    stopped = False
    counts = {"ok": 0, "failed": 0, "interrupted": 0}
    for job in [*beds.values(), *todo]:
        is_bed = job["id"] in beds
        if left() is not None and left() <= 0:
            stopped = True
            break
        after = None if is_bed else bed_outcomes.get(job.get("bed"))
        o = run_job(job, device, after, timeout=left())
        if is_bed:
            bed_outcomes[job["id"]] = o
        else:
            if o["status"] == "ok":
                o = with_measures(o, job)
            outcomes[job["id"]] = o
            write_table(sweep, impacts, outcomes)
        counts[o["status"] if o["status"] in counts else "failed"] += not is_bed
        say(f"  {o['id']}: {o['status']}{' (already done)' if o.get('skipped') else ''}"
            f"{' — ' + o['error'] if o.get('error') else ''}   [done {counts['ok']}, failed {counts['failed']}, "
            f"interrupted {counts['interrupted']}]")
        if o["status"] == "interrupted":
            stopped = True
            break
    rows = write_table(sweep, impacts, outcomes)
    pending = sum(1 for r in rows if r["status"] in ("pending", "interrupted"))
    say(f"table: {sweep.out / 'table.csv'}" + (f" ({pending} run(s) left for the next call: --max-time reached)"
                                              if stopped else ""))
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m demwarp.sweep", description="Run a demwarp parameter sweep on Dask.")
    p.add_argument("sweep", help="sweep file (YAML)")
    p.add_argument("--scheduler", default="local",
                   help="local (a new local Dask cluster), serial (one run after another, no Dask) or a scheduler "
                        "address")
    p.add_argument("--max-time", type=float, help="serial: start no run after this many seconds; stop the one "
                                                  "running then with a checkpoint (the next call resumes it)")
    p.add_argument("--skip-done", metavar="TABLE", help="leave out the runs this table lists as ok (by run id)")
    p.add_argument("--workers", type=int, help="workers of the local cluster (default: one per GPU, else per core)")
    p.add_argument("--gpus", help="cuda: the local cluster's GPUs, one worker each: all (default), a count, or a "
                                  "list such as 0,2 (entries of CUDA_VISIBLE_DEVICES where it is set)")
    p.add_argument("--out", help="output directory (default: the sweep's out)")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    for name in ("distributed", "tornado", "bokeh"):
        logging.getLogger(name).setLevel(logging.WARNING)
    try:
        sweep = load_sweep(a.sweep, out=a.out)
        if a.max_time is not None and a.scheduler != "serial":
            raise ConfigError([("--max-time", "needs --scheduler serial (a Dask sweep runs its runs at once)")])
        skip = done_runs(a.skip_done) if a.skip_done else set()
        rows = run_sweep(sweep, scheduler=a.scheduler, workers=a.workers, gpus=a.gpus, quiet=a.quiet,
                         max_time=a.max_time, skip=skip)
    except ConfigError as exc:
        for line in exc.lines():
            print(f"error: {line}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: interrupted; finished runs are kept, run the sweep again to go on", file=sys.stderr)
        return 130
    if any(r["status"] in ("failed", "invalid") for r in rows):
        return 1
    if any(r["status"] in ("pending", "interrupted") for r in rows):
        return 4  # --max-time reached: call again to go on
    return 0


if __name__ == "__main__":
    sys.exit(main())
