"""Sweeps over the GPUs of a host (issue 23), on the CPU: workers stand in for GPUs. Each worker of the local
GPU cluster sees one GPU and offers one GPU resource, a run takes one, and a worker lost mid-run has its run
stopped and finished elsewhere."""

import itertools
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml

from demwarp.errors import ConfigError
from demwarp.gpu_cluster import choose_gpus, task_resources, visible_gpus, worker_device

ROOT = Path(__file__).resolve().parents[1]


def test_the_gpus_a_sweep_uses():
    assert choose_gpus(None, ["0", "1", "2"]) == choose_gpus("all", ["0", "1", "2"]) == ["0", "1", "2"]
    assert choose_gpus("2", ["0", "1", "2"]) == ["0", "1"]
    assert choose_gpus("2,0", ["0", "1", "2"]) == ["2", "0"]
    for bad in ("4", "0", "1,1", "3,7", "gpu0", ""):
        with pytest.raises(ConfigError) as err:
            choose_gpus(bad, ["0", "1", "2"])
        assert "--gpus" in str(err.value)
    with pytest.raises(ConfigError, match="no CUDA GPU"):
        choose_gpus("all", [])


def test_the_visible_gpus_follow_cuda_visible_devices(monkeypatch):
    monkeypatch.setenv("CUDA_VISIBLE_DEVICES", "3, 1")
    assert visible_gpus() == ["3", "1"] and worker_device("cuda") == "cuda"
    monkeypatch.setenv("CUDA_VISIBLE_DEVICES", "-1")
    assert visible_gpus() == []
    monkeypatch.setenv("CUDA_VISIBLE_DEVICES", "5")
    assert worker_device("cuda") == "cuda:0" and worker_device("cpu") == "cpu"
    monkeypatch.delenv("CUDA_VISIBLE_DEVICES")
    assert visible_gpus(count=2) == ["0", "1"] and worker_device("cuda") == "cuda"


class _Client:
    def __init__(self, resources):
        self.resources = resources

    def scheduler_info(self):
        return {"workers": {f"w{k}": {"resources": r} for k, r in enumerate(self.resources)}}


def test_a_run_takes_a_gpu_only_where_every_worker_offers_one():
    assert task_resources(_Client([{"GPU": 1}, {"GPU": 1}])) == {"GPU": 1}
    assert task_resources(_Client([{"GPU": 1}, {}])) is None
    assert task_resources(_Client([])) is None


def _busy(seconds):
    start = time.time()
    time.sleep(seconds)
    return os.environ.get("CUDA_VISIBLE_DEVICES"), os.getpid(), start, time.time()


@pytest.fixture(scope="module")
def cluster():
    pytest.importorskip("distributed")
    from distributed import Client

    from demwarp.gpu_cluster import gpu_cluster

    with gpu_cluster(["3", "5"]) as c, Client(c) as client:
        client.wait_for_workers(2)
        yield c, client


def test_each_worker_sees_its_gpu_alone_and_runs_one_task_at_a_time(cluster):
    _, client = cluster
    assert sorted(client.run(lambda: os.environ["CUDA_VISIBLE_DEVICES"]).values()) == ["3", "5"]
    assert set(client.run(worker_device, "cuda").values()) == {"cuda:0"}
    resources = task_resources(client)
    assert resources == {"GPU": 1}
    done = client.gather([client.submit(_busy, 0.4, resources=resources, pure=False) for _ in range(6)])
    assert {gpu for gpu, _, _, _ in done} == {"3", "5"}  # both GPUs worked
    for gpu in ("3", "5"):
        spans = sorted((a, b) for g, _, a, b in done if g == gpu)
        assert all(b0 <= a1 for (_, b0), (a1, _) in itertools.pairwise(spans)), spans  # one at a time


def test_a_run_gets_sigterm_when_its_worker_dies(tmp_path):
    """The command a worker starts gets SIGTERM when the worker's process dies (the scene then checkpoints)."""
    from demwarp.sweep import _term_with_parent

    if not sys.platform.startswith("linux"):
        pytest.skip("PR_SET_PDEATHSIG is Linux's")
    mark = tmp_path / "terminated"
    child = (f"import signal, sys, time, pathlib\n"
             f"signal.signal(signal.SIGTERM, lambda *a: (pathlib.Path({str(mark)!r}).write_text('x'), sys.exit(0)))\n"
             f"time.sleep(60)\n")
    worker = (f"import subprocess, sys, time\nfrom demwarp.sweep import _term_with_parent\n"
              f"p = subprocess.Popen(_term_with_parent([sys.executable, '-c', {child!r}]))\n"
              f"print(p.pid, flush=True)\ntime.sleep(60)\n")
    parent = subprocess.Popen([sys.executable, "-c", worker], stdout=subprocess.PIPE, text=True)
    child_pid = int(parent.stdout.readline())
    time.sleep(1.0)  # (the child has exec'd its command and set its handler)
    parent.kill()
    parent.wait()
    for _ in range(100):
        if mark.exists():
            break
        time.sleep(0.05)
    assert mark.exists()
    with pytest.raises(ProcessLookupError):
        for _ in range(100):
            os.kill(child_pid, 0)
            time.sleep(0.05)
    assert _term_with_parent(["x"])[-1] == "x"


def test_a_retry_waits_for_the_earlier_attempt(tmp_path):
    """A run's folder is locked while a run is in it: a second attempt (a lost worker's retry) starts after the
    first one has let go."""
    import fcntl

    from demwarp.sweep import run_job

    job = {"id": "run-x", "dir": str(tmp_path / "run-x"), "scene": {"name": "bad"}, "overrides": {}}
    (tmp_path / "run-x").mkdir()
    held = open(tmp_path / "run-x" / ".running", "w")
    fcntl.flock(held, fcntl.LOCK_EX)
    result = {}
    t = threading.Thread(target=lambda: result.update(run_job(job, "cpu")))
    t.start()
    time.sleep(1.5)
    assert t.is_alive() and not result  # waiting for the lock
    held.close()
    t.join(120)
    assert result["status"] == "failed"  # (a scene without its keys: it ran once the lock was free)


def _scenario_processes(run_dir):
    """PIDs of the processes whose command line names ``run_dir``."""
    found = []
    for proc in Path("/proc").iterdir():
        if proc.name.isdigit():
            try:
                if str(run_dir) in (proc / "cmdline").read_bytes().decode(errors="replace"):
                    found.append(int(proc.name))
            except OSError:
                pass
    return found


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_run_whose_worker_is_lost_finishes_on_another(cluster, tmp_path, capsys):
    """A sweep on the two-GPU cluster: the worker running an impact is killed mid-run; its run gets SIGTERM (it
    checkpoints and stops), Dask hands it to a worker again, and every run ends ok."""
    from demwarp.sweep import load_sweep, run_sweep

    c, client = cluster
    s = yaml.safe_load((ROOT / "scenarios" / "sweep_small.yaml").read_text())
    s.update(base=str(ROOT / "scenarios" / "sweep_small_base.yaml"), device="cpu", runs=[],
             grid={"stages.impact.projectile.drop_height": [0.02, 0.05]}, set={"stages.impact.duration": 0.04})
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(s))
    sweep = load_sweep(path, out=tmp_path / "out")
    killed = {}

    def kill_one():
        deadline = time.time() + 300
        while time.time() < deadline and not killed:
            for run in (tmp_path / "out" / "runs").glob("run-*"):
                if _scenario_processes(run) and (run / "result.h5").exists():  # the scene runs, past its setup
                    for addr, keys in client.processing().items():
                        if run.name in keys:
                            killed.update(run=run, pid=client.run(os.getpid, workers=[addr])[addr])
                            os.kill(killed["pid"], signal.SIGKILL)
                            return
            time.sleep(0.2)

    killer = threading.Thread(target=kill_one)
    killer.start()
    rows = run_sweep(sweep, scheduler=c.scheduler_address, quiet=True)
    killer.join()
    assert killed, "no run was caught mid-run"
    assert [r["status"] for r in rows] == ["ok", "ok"], rows
    assert not _scenario_processes(killed["run"])  # the lost worker's run did not run on
    assert float(next(r for r in rows if r["run"] == killed["run"].name)["penetration_depth"]) > 0
    client.wait_for_workers(2)  # (the nanny restarted the killed worker)


def test_a_cuda_sweep_gets_one_worker_per_chosen_gpu(monkeypatch):
    """``client_for`` for cuda: the GPUs that --gpus picks among the visible ones, one worker each, registered
    (with their resources) before the first run is submitted."""
    pytest.importorskip("distributed")
    from demwarp.sweep import client_for

    monkeypatch.setenv("CUDA_VISIBLE_DEVICES", "4,6,7")
    with client_for("local", None, "cuda", gpus="6,4") as client:
        assert sorted(client.run(lambda: os.environ["CUDA_VISIBLE_DEVICES"]).values()) == ["4", "6"]
        assert task_resources(client) == {"GPU": 1}
        client.cluster.close()
    with pytest.raises(ConfigError, match="--gpus"):
        client_for("local", None, "cuda", gpus="5")
