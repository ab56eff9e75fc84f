"""A projectile's contact springs follow ``contact.pair_history`` as a grain pair's do (docs/physics.md §7.2): the
few-body case of benchmarks/few_body_vs_liggghts.py (a 5 mm sphere sliding on three 1 mm grains, which leave it
and touch it again after about 540 steps) gives the same trajectory whether the sphere is a grain or the
projectile, in either bookkeeping. (With ``keep_until_rebuild`` both match LIGGGHTS 3.8 to rounding:
benchmarks/NOTES.md §25.)"""

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import few_body_vs_liggghts as few_body


@pytest.mark.parametrize("pair_history", ["keep_until_rebuild", "zero_at_separation"])
def test_the_projectile_keeps_its_springs_as_a_grain_pair(tmp_path, pair_history):
    grains, sphere = few_body.bodies(0.02, 0.0)
    runs = {}
    for as_projectile in (False, True):
        work = tmp_path / str(as_projectile)
        work.mkdir()
        runs[as_projectile] = few_body.run_demwarp(grains, sphere, 8e-7, 1500, 50, "float64", as_projectile, work,
                                                   pair_history)
    a, b = runs[False], runs[True]
    assert np.abs(a["x"] - b["x"]).max() < 1e-13  # (the re-contact at step ~540 included: 1e-8 m apart before)
    assert np.abs(a["w"] - b["w"]).max() < 1e-8
