"""result.h5 read with other tools' H5MD readers over the whole series: pyh5md (the H5MD reference library) and
MDAnalysis (through demwarp.io.mdanalysis, its H5MD reader adapted to SI units and demwarp's layout); the units
module, fixed-length ASCII units and the author."""

import h5py
import numpy as np
import pytest

pyh5md = pytest.importorskip("pyh5md")


def test_units_module_and_fixed_length_ascii_units(pipeline_run):
    """/h5md/modules/units exists (version 1.0, SI), every unit attribute is a fixed-length ASCII string, and the
    author is the scene's output.author."""
    units = []
    with h5py.File(pipeline_run / "result.h5") as f:
        module = f["h5md/modules/units"]
        assert list(module.attrs["version"]) == [1, 0] and module.attrs["system"] == b"SI"
        assert f["h5md/author"].attrs["name"] == b"Test Author"

        def visit(name, obj):
            if "unit" in obj.attrs:
                units.append((name, obj.attrs.get_id("unit").get_type()))

        f.visititems(visit)
    assert len(units) > 20
    for name, t in units:
        assert isinstance(t, h5py.h5t.TypeStringID) and not t.is_variable_str(), name
        assert t.get_cset() == h5py.h5t.CSET_ASCII, name


def test_pyh5md_reads_every_frame(pipeline_run):
    """pyh5md opens both beds' particle groups: frames, times, steps, positions and velocities as written, the
    units as H5MD strings."""
    with h5py.File(pipeline_run / "result.h5") as f:
        want = {g: {k: f[f"particles/{g}/{k}"][...] for k in ("position/value", "velocity/value", "position/time",
                                                            "position/step")} for g in ("settled", "grains")}
    with pyh5md.File(str(pipeline_run / "result.h5"), "r") as f:
        assert f.attrs is not None and "creator" in f["h5md"]
        for group, w in want.items():
            g = f.particles_group(group)
            pos, vel = pyh5md.element(g, "position"), pyh5md.element(g, "velocity")
            np.testing.assert_array_equal(pos.value[...], w["position/value"])
            np.testing.assert_array_equal(vel.value[...], w["velocity/value"])
            np.testing.assert_array_equal(pos.time[...], w["position/time"])
            np.testing.assert_array_equal(pos.step[...], w["position/step"])
            assert pos.value.attrs["unit"] == b"m" and vel.value.attrs["unit"] == b"m s-1"
        assert len(want["settled"]["position/time"]) > 1 and len(want["grains"]["position/time"]) > 1


def test_mdanalysis_universe_over_the_whole_series(pipeline_run):
    """MDAnalysis iterates each bed's frames: count, time, step, positions and velocities equal the datasets;
    the atoms carry the grains' stable ids, radii and material names."""
    pytest.importorskip("MDAnalysis")
    from demwarp.io.mdanalysis import universe

    for group in ("settled", "grains"):
        u = universe(pipeline_run / "result.h5", group)
        with h5py.File(pipeline_run / "result.h5") as f:
            g = f[f"particles/{group}"]
            x, v = g["position/value"][...], g["velocity/value"][...]
            t, s, ids, r = g["position/time"][...], g["position/step"][...], g["id"][...], g["radius"][...]
        assert u.trajectory.n_frames == len(t) and u.atoms.n_atoms == x.shape[1]
        np.testing.assert_array_equal(u.atoms.ids, ids)
        np.testing.assert_allclose(u.atoms.radii, r)
        assert set(u.atoms.types) == {"sand"}
        for k, ts in enumerate(u.trajectory):
            assert ts.time == pytest.approx(t[k]) and ts.data["step"] == s[k]
            np.testing.assert_array_equal(u.atoms.positions, x[k])
            np.testing.assert_array_equal(u.atoms.velocities, v[k])


def test_mdanalysis_names_a_missing_group(pipeline_run):
    pytest.importorskip("MDAnalysis")
    from demwarp.io.mdanalysis import universe

    with pytest.raises(ValueError, match="no particle group 'beads'.*grains"):
        universe(pipeline_run / "result.h5", "beads")
