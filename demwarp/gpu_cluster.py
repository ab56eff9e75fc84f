"""A local Dask cluster of one worker per GPU, for sweeps (dask-cuda's ``LocalCUDACluster`` pattern, on
``distributed`` alone).

Worker k's process sees one GPU, ``CUDA_VISIBLE_DEVICES=<gpus[k]>``, so its runs use ``cuda:0`` and create no
context on the other GPUs. Each worker offers one ``GPU`` resource, and the sweep asks one per task, so that a
worker runs one simulation at a time. A SLURM user gets the same from dask-jobqueue with one GPU per job and
``--resources GPU=1`` among the worker's options: the job's ``CUDA_VISIBLE_DEVICES`` pins the worker.
"""

from __future__ import annotations

import logging
import os

from .errors import ConfigError


def gpu_count() -> int:
    """CUDA devices Warp sees here (0 without a driver)."""
    try:
        from .core.simulation import init_warp

        return init_warp().get_cuda_device_count()
    except Exception:  # noqa: BLE001  (no Warp CUDA: the CPU does the work)
        return 0


def visible_gpus(count=None) -> list[str]:
    """The GPUs this process may hand to workers, as ``CUDA_VISIBLE_DEVICES`` entries: that variable's entries
    when it is set (an empty list for "" or "-1"), else "0" … "n-1" for the ``count`` devices (None: those that
    Warp sees)."""
    env = os.environ.get("CUDA_VISIBLE_DEVICES")
    if env is not None:
        entries = [g.strip() for g in env.split(",") if g.strip()]
        return [] if entries[:1] == ["-1"] else entries
    if count is None:
        count = gpu_count()
    return [str(k) for k in range(count)]


def choose_gpus(spec, available: list[str]) -> list[str]:
    """The GPUs a sweep uses: ``spec`` "all" (or None) for every one ``available``, a number N for the first N, or
    a comma-separated list of entries of ``available``; a ConfigError line names ``--gpus`` otherwise."""
    text = "all" if spec is None else str(spec).strip()
    listed = ", ".join(available)
    if not available:
        raise ConfigError([("--gpus", "no CUDA GPU is visible here: run the sweep with device: cpu, or on GPUs")])
    if text == "all":
        return list(available)
    if text.isdigit():
        n = int(text)
        if not 1 <= n <= len(available):
            raise ConfigError([("--gpus", f"{n} GPUs asked for, {len(available)} visible here ({listed})")])
        return list(available[:n])
    chosen = [g.strip() for g in text.split(",") if g.strip()]
    unknown = [g for g in chosen if g not in available]
    if unknown or not chosen or len(set(chosen)) != len(chosen):
        raise ConfigError([("--gpus", f"'{text}' is not 'all', a count or a list of distinct visible GPUs ({listed})")])
    return chosen


def worker_spec(gpu: str) -> dict:
    """The spec of the worker of GPU ``gpu``: a nanny-managed process with one thread, that GPU alone visible, one
    ``GPU`` resource."""
    from distributed import Nanny

    return {"cls": Nanny, "options": {"nthreads": 1, "env": {"CUDA_VISIBLE_DEVICES": gpu},
                                      "resources": {"GPU": 1}, "name": f"gpu-{gpu}"}}


def gpu_cluster(gpus: list[str], *, silence_logs=logging.WARNING):
    """A local cluster with one worker per entry of ``gpus`` (see the module docstring); its dashboard on a free
    port."""
    from distributed import Scheduler
    from distributed.deploy.spec import SpecCluster

    scheduler = {"cls": Scheduler, "options": {"dashboard_address": ":0"}}
    return SpecCluster(workers={f"gpu-{g}": worker_spec(g) for g in gpus}, scheduler=scheduler,
                       silence_logs=silence_logs, name="demwarp-gpus")


def task_resources(client) -> dict | None:
    """``{"GPU": 1}`` when every worker of ``client``'s cluster offers a GPU resource (each task then takes a GPU
    of its own), else None."""
    workers = client.scheduler_info().get("workers", {}).values()
    if workers and all(w.get("resources", {}).get("GPU", 0) >= 1 for w in workers):
        return {"GPU": 1}
    return None


def worker_device(device: str) -> str:
    """The Warp device of a run on this worker: ``cuda:0`` where the worker sees one GPU (this module's cluster, or
    a scheduler's job pinned to one), else ``device`` as given ("cuda": Warp's default GPU)."""
    if device != "cuda":
        return device
    if len(visible_gpus(count=0)) == 1:
        return "cuda:0"
    return device
