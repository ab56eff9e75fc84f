"""Reading a run's ``result.h5``: the scene, the results, the projectile's samples and the grain frames, as plain
arrays in SI units, as the schema lays them out (:mod:`demwarp.io.schema`). What is derived from them (the
trajectory from the first contact, results tables) is :mod:`demwarp.results`, the public name.

Nothing here writes; a file still being written (or cut short by a killed run) opens too.
"""

from __future__ import annotations

import h5py
import numpy as np

from . import schema


class Result:
    """An open ``result.h5`` (read-only). Use as a context manager or call :meth:`close`."""

    def __init__(self, path):
        self.path = str(path)
        self.file = h5py.File(self.path, "r", locking=False)
        from ..config import load_scene_text

        self.scene_yaml = str(self.file["parameters"].attrs["scene_yaml"])
        self.scene = load_scene_text(self.scene_yaml, source=self.path)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self.file.close()

    # ---------------------------------------------------------------- scalars
    @property
    def results(self) -> dict:
        """``/results`` (SI; NaN where a measure is undefined); empty while a run is going on."""
        return {k: float(v) for k, v in self.file["results"].attrs.items()} if "results" in self.file else {}

    @property
    def result_units(self) -> dict:
        """The unit of each ``/results`` measure (``/results/units``; empty for a file written before them)."""
        if schema.RESULT_UNITS_GROUP not in self.file:
            return {}
        return {k: str(v) for k, v in self.file[schema.RESULT_UNITS_GROUP].attrs.items()}

    @property
    def stages(self) -> dict:
        """``/stages/<NN_kind>`` attributes (steps, wall time, simulated times, stage results) by stage name."""
        if "stages" not in self.file:
            return {}
        return {name: dict(g.attrs) for name, g in self.file["stages"].items()}

    def observable(self, name: str):
        """(time [s], value) of ``/observables/<name>``."""
        g = self.file["observables"][name]
        return g["time"][...], g["value"][...]

    # ---------------------------------------------------------------- projectile
    @property
    def has_projectile(self) -> bool:
        return schema.projectile("position") in self.file

    def projectile_series(self) -> dict:
        """The projectile's samples: time [s] (S,), position, velocity, angular_velocity, force, torque (S, 3);
        ValueError for a run without a projectile."""
        if not self.has_projectile:
            raise ValueError(f"{self.path}: the run has no projectile (its scene has no impact stage, or the impact "
                             f"has not started)")
        g = self.file[schema.projectile()]
        out = {"time": g["position/time"][...]}
        for name in schema.PROJECTILE_FIELDS:
            out[name] = g[f"{name}/value"][...]
        return out

    def projectile_mass(self) -> float:
        """m_p [kg] from the scene's impact stage (material density, diameter)."""
        spec = self.impact_spec()
        rho = self.scene.materials[spec.material].density
        return rho * np.pi / 6.0 * spec.diameter**3

    def impact_spec(self):
        """The projectile block of the scene's (last) impact stage."""
        stages = [s for s in self.scene.stages if s.kind == "impact"]
        if not stages:
            raise ValueError(f"{self.path}: the scene has no impact stage")
        return stages[-1].projectile

    @property
    def gravity(self) -> float:
        return float(np.linalg.norm(self.scene.gravity))

    # ---------------------------------------------------------------- grains
    def beds(self) -> list:
        """Names of the particle groups (one per bed: ``settled`` before the trim, ``grains`` after)."""
        return list(self.file["particles"].keys())

    def frame_times(self, bed: str = schema.GRAINS) -> np.ndarray:
        return self.file[schema.particles(bed, "position/time")][...]

    def frame(self, k: int = -1, bed: str = schema.GRAINS) -> dict:
        """Grain snapshot ``k`` of ``bed`` (stable-id order): time [s], x, v, w (N, 3), radius (N,), species (N,)."""
        g = self.file[schema.particles(bed)]
        frames = g["position/value"].shape[0]
        if frames == 0:
            raise ValueError(f"{self.path}: /particles/{bed} holds no frame")
        k = k % frames
        return {"time": float(g["position/time"][k]), "x": g["position/value"][k].astype(np.float64),
                "v": g["velocity/value"][k].astype(np.float64), "w": g["angular_velocity/value"][k].astype(np.float64),
                "radius": g["radius"][...], "species": g["species"][...]}

    def frame_near(self, time: float, bed: str = schema.GRAINS) -> dict:
        """The snapshot closest to simulated ``time`` [s]."""
        return self.frame(int(np.argmin(np.abs(self.frame_times(bed) - time))), bed)

    @property
    def container(self):
        return self.scene.container

    def grain_density(self) -> float:
        """ρ [kg/m³] of the grains' material (the first grain's)."""
        f = self.frame(0, self.beds()[-1])
        names = [n.decode() if isinstance(n, bytes) else str(n)
                 for n in self.file[schema.particles(self.beds()[-1], "species")].attrs["names"]]
        return self.scene.materials[names[int(f["species"][0])]].density


def open_result(path, cls=None) -> Result:
    """Open a run's ``result.h5`` (a path to the file or to the run's directory) as a ``cls`` (default
    :class:`Result`)."""
    import pathlib

    p = pathlib.Path(path)
    if p.is_dir():
        p = p / "result.h5"
    return (cls or Result)(p)
