"""Numerical stability of the integration (issue 6), run by hand:

    python benchmarks/stability.py [--device cpu] [--steps 100000]

1. Energy drift: 216 elastic (e = 1), frictionless grains colliding on a floor without gravity; kinetic + Hertz
   elastic energy over ``--steps`` steps at 0.1 T_R, float32 and float64: the relative drift per 10^5 steps.
2. Time-step sweep: the same bed under gravity with the study's damping (e = 0.6) and friction, released from a
   compressed state (grains overlapping by 2 % of a radius) at Δt = f T_R for f from 0.1 to 1.4: the fraction
   where the integration first blows up (NaN, an overlap above half a radius, or a speed above 100 m/s).
   demwarp refuses Δt > 0.5 T_R and warns above 0.1 T_R.

Writes ``benchmarks/results/stability_<device>_<date>.json``.
"""

from __future__ import annotations

import argparse
import datetime
import json
import pathlib
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))
try:
    import demwarp.kernels  # noqa: F401  (installed, or on PYTHONPATH with its kernels)
except ImportError:  # a plain checkout: the package from the repository
    sys.path.insert(0, str(HERE.parent))


def energy_drift(device, precision, steps, samples=20):
    from conftest import bed_simulation, random_bed
    from test_stability import ELASTIC, _total_energy

    g = random_bed(216, d_min=1.0e-3, d_max=1.4e-3, spacing=1.0, speed=0.5)
    sim = bed_simulation(pathlib.Path(tempfile.mkdtemp()), g, device, precision=precision, gravity=0.0, mu=0.0,
                         mu_r=0.0, container="{shape: floor, material: steel}",
                         extra=[*ELASTIC, "time_step={rayleigh_fraction: 0.1}"])
    sim.solver.setup()
    e0 = _total_energy(sim)
    series = []
    t = time.perf_counter()
    for _ in range(samples):
        sim.solver.advance(steps // samples)
        series.append(_total_energy(sim))
    wall = time.perf_counter() - t
    rel = (np.array(series) - e0) / e0
    return {"precision": precision, "steps": steps, "dt_over_rayleigh": sim.model.time_step / sim.model.rayleigh_time,
            "relative_energy_final": float(rel[-1]), "relative_energy_max_abs": float(np.max(np.abs(rel))),
            "drift_per_1e5_steps": float(rel[-1] * 1e5 / steps), "wall_s": wall}


def blows_up(device, fraction, steps):
    from conftest import bed_simulation, random_bed

    from demwarp.errors import ConfigError, InstabilityError

    g = random_bed(216, d_min=1.0e-3, d_max=1.4e-3, spacing=0.97, speed=0.5)  # compressed: overlaps ~2 % R
    try:
        sim = bed_simulation(pathlib.Path(tempfile.mkdtemp()), g, device, precision="float64",
                             container="{shape: box, size: [0.012, 0.012], material: steel}",
                             extra=[f"time_step={{rayleigh_fraction: {fraction}}}"])
    except ConfigError as exc:  # refused by the scene check
        return {"fraction": fraction, "refused": True, "unstable": None, "message": str(exc)}
    try:
        sim.solver.advance(steps)
    except InstabilityError as exc:
        return {"fraction": fraction, "refused": False, "unstable": True, "message": str(exc)}
    o = sim.solver.observables()
    return {"fraction": fraction, "refused": False, "unstable": False, "max_overlap_ratio": o.max_overlap_ratio,
            "kinetic_energy": o.kinetic_energy}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--device", default="cpu")
    p.add_argument("--steps", type=int, default=100_000)
    p.add_argument("--sweep-steps", type=int, default=20_000)
    p.add_argument("--out", default=str(HERE / "results"))
    a = p.parse_args(argv)
    from demwarp.core.simulation import init_warp

    wp = init_warp()
    drift = [energy_drift(a.device, prec, a.steps) for prec in ("float64", "float32")]
    for d in drift:
        print(f"energy drift {d['precision']}: {d['drift_per_1e5_steps']:+.3g} per 1e5 steps "
              f"(max |ΔE|/E {d['relative_energy_max_abs']:.3g} over {d['steps']} steps at "
              f"{d['dt_over_rayleigh']:.2f} T_R)", flush=True)
    from demwarp.core import model

    limit = model.RAYLEIGH_FRACTION_LIMIT
    model.RAYLEIGH_FRACTION_LIMIT = 10.0  # let the sweep go past the refusal limit
    sweep = []
    try:
        for f in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.4):
            r = blows_up(a.device, f, a.sweep_steps)
            sweep.append(r)
            print(f"dt = {f:.2f} T_R: " + ("refused" if r["refused"] else "UNSTABLE" if r["unstable"] else
                                           f"stable, max overlap {r['max_overlap_ratio']:.3g} R"), flush=True)
    finally:
        model.RAYLEIGH_FRACTION_LIMIT = limit
    first_bad = next((r["fraction"] for r in sweep if r["unstable"]), None)
    print(f"first unstable fraction: {first_bad} (refusal limit {limit})")
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    date = datetime.date.today().isoformat()
    dev = wp.get_device(a.device)
    path = out / f"stability_{'cuda' if dev.is_cuda else 'cpu'}_{date}.json"
    path.write_text(json.dumps({"meta": {"date": date, "device_name": dev.name,
                                         "command": " ".join(["python", "benchmarks/stability.py", *sys.argv[1:]])},
                                "energy_drift": drift, "time_step_sweep": sweep, "first_unstable_fraction": first_bad},
                               indent=1))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
