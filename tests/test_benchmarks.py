"""The hand-run benchmarks still run: a tiny case of ``benchmarks/throughput.py`` on the CPU (no timing asserted)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def throughput():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import throughput as module
    finally:
        sys.path.remove(str(BENCHMARKS))
    return module


def test_throughput_reports_every_phase(throughput, tmp_path):
    """One tile of study grains with the projectile, 20 steps: the JSON record has the phases issue 5 asks for
    (their shares summing to one), the rebuild count, the roofline bytes and the memory census."""
    throughput.main(["--device", "cpu", "--sizes", "1000", "--steps", "20", "--block", "10", "--out", str(tmp_path),
                     "--tag", "_smoke"])
    (path,) = tmp_path.glob("throughput_cpu_smoke_*.json")
    (record,) = json.loads(path.read_text())["records"]
    shares = record["phase_share"]
    assert set(shares) == {"integration", "grain_grain", "walls", "projectile", "rebuild", "output"}
    assert all(v >= 0.0 for v in shares.values())
    assert sum(shares.values()) == pytest.approx(1.0)
    assert record["grains"] > 500 and record["steps"] == 20
    assert record["ms_per_step"] > 0.0 and record["grain_steps_per_s"] > 0.0
    assert record["listed_per_grain"] > record["contacts_per_grain"] > 0.5  # a settled bed: grains touch
    assert record["min_bytes_per_grain_step"] > 100.0
    kernels = record["min_bytes_per_grain_step_by_kernel"]
    assert set(kernels) == {"integration", "forces"}
    assert sum(kernels.values()) == pytest.approx(record["min_bytes_per_grain_step"])
    # the roofline, measured in the same run: the copy bandwidth and the least time of a step's bytes at it
    assert record["copy_GB_per_s"] > 0.1
    assert record["roofline_ms_per_step"] == pytest.approx(
        record["min_bytes_per_grain_step"] * record["grains"] / (record["copy_GB_per_s"] * 1e9) * 1e3)
    assert record["roofline_fraction"] == pytest.approx(record["roofline_ms_per_step"] / record["ms_per_step"])
    assert all(v > 0.0 for v in record["kernel_GB_per_s"].values())
    assert record["memory_bytes_per_grain"] > 500.0
    assert record["projectile_depth_m"] > 0.0


def test_register_occupancy_on_sm90():
    """benchmarks/cuda_frames.occupancy against the CUDA occupancy calculator's figures for sm_90 at 256 threads a
    block: 32 registers fill an SM, 64 half of it, the force kernel's cap of 80 holds three blocks (37.5 %), 128 two."""
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import cuda_frames
    finally:
        sys.path.remove(str(BENCHMARKS))
    assert [cuda_frames.occupancy(r) for r in (32, 64, 80, 128, 255)] == [1.0, 0.5, 0.375, 0.25, 0.125]
