"""Reading a run's ``result.h5`` for analysis: the scene, the results, the projectile's trajectory and the grain
frames, as plain arrays in SI units (the layout: :mod:`demwarp.io.schema`; the public name: ``demwarp.results``).

    from demwarp.results import open_result
    with open_result("runs/impact-small/result.h5") as r:
        print(r.results["penetration_depth"])
        traj = r.trajectory()            # t since contact, depth y, V_y, a_y, ...
        frame = r.frame(-1)              # the last grain snapshot of the last bed

Nothing here writes; a file still being written (or cut short by a killed run) opens too.
"""

from __future__ import annotations

from dataclasses import dataclass

import h5py
import numpy as np

from .. import analysis
from . import schema


@dataclass
class Trajectory:
    """The projectile's trajectory from its first contact (the study's t = 0), SI units.

    time: [s] since contact; depth: y = z_s − (z_c − R) [m], positive downward (the study's y);
    velocity_y: V_y [m/s] (negative downward); deceleration: a_y = F_c,z/m_p − g [m/s²], positive upward;
    position, velocity, angular_velocity, force: the raw (S, 3) samples from contact on.
    """

    time: np.ndarray
    depth: np.ndarray
    velocity_y: np.ndarray
    deceleration: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    force: np.ndarray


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
        """The projectile's samples: time [s] (S,), position, velocity, angular_velocity, force, torque (S, 3)."""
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

    def trajectory(self) -> Trajectory:
        """The projectile's trajectory from its first contact (see :class:`Trajectory`)."""
        s = self.projectile_series()
        touching = np.nonzero(np.linalg.norm(s["force"], axis=1) > 0)[0]
        if touching.size == 0:
            raise ValueError(f"{self.path}: the projectile never touched a grain")
        k0 = int(touching[0])
        spec = self.impact_spec()
        z_s = self.results.get("surface_height", np.nan)
        cut = {k: v[k0:] for k, v in s.items()}
        return Trajectory(
            time=cut["time"] - cut["time"][0],
            depth=z_s - (cut["position"][:, 2] - 0.5 * spec.diameter),
            velocity_y=cut["velocity"][:, 2],
            deceleration=analysis.vertical_deceleration(cut["force"][:, 2], self.projectile_mass(), self.gravity),
            position=cut["position"], velocity=cut["velocity"], angular_velocity=cut["angular_velocity"],
            force=cut["force"],
        )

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


def open_result(path) -> Result:
    """Open a run's ``result.h5`` (a path to the file or to the run's directory)."""
    import pathlib

    p = pathlib.Path(path)
    if p.is_dir():
        p = p / "result.h5"
    return Result(p)


def run_row(result: Result) -> dict:
    """One row of a results table: the run's name and directory, its impact parameters (drop height h,
    projectile diameter, V_p, spin ω, K_ω/K_v, spin axis label, the friction of each material pair) and every
    ``/results`` measure, plus the revolution angle α about the spin axis."""
    sc = result.scene
    row = {"name": sc.name, "run": str(__import__("pathlib").Path(result.path).parent),
           "device_name": str(result.file["h5md/creator"].attrs.get("device", ""))}
    for inter in sc.interactions:
        a, b = inter.between
        row[f"friction_{a}_{b}"] = inter.friction
        row[f"rolling_friction_{a}_{b}"] = inter.rolling_friction
    row.update(_friction_by_role(result))
    row.update(result.results)
    if any(s.kind == "impact" for s in sc.stages):
        spec = result.impact_spec()
        g = result.gravity
        v_p = float(np.sqrt(2 * g * spec.drop_height))
        if spec.spin_ratio is not None:
            omega = analysis.spin_for_ratio(spec.spin_ratio, v_p, spec.diameter) * np.asarray(spec.spin_axis, float)
        else:
            omega = np.asarray(spec.spin, dtype=float)
        axis = omega / np.linalg.norm(omega) if np.linalg.norm(omega) > 0 else np.array([0.0, 0.0, 1.0])
        row.update(drop_height=spec.drop_height, projectile_diameter=spec.diameter, impact_speed=v_p,
                   impact_x=spec.position[0], impact_y=spec.position[1],
                   spin=float(np.linalg.norm(omega)), spin_ratio=analysis.spin_ratio(np.linalg.norm(omega), v_p,
                                                                                     spec.diameter),
                   spin_axis_label="none" if not np.any(omega) else
                   ("vertical" if abs(axis[2]) > 0.99 else "horizontal" if abs(axis[2]) < 0.01 else "oblique"))
        if result.has_projectile and np.any(omega):
            try:
                tr = result.trajectory()
                row["revolution_angle"] = analysis.revolution_angle(tr.time, tr.angular_velocity, axis)
            except ValueError:
                row["revolution_angle"] = float("nan")
    return row


def _friction_by_role(result: Result) -> dict:
    """The friction of each pair by the roles of its bodies, whatever the materials are named: ``friction_grains``
    and ``rolling_friction_grains`` (grain-grain), ``..._projectile`` (grain-projectile, for a run with an
    impact) and ``..._wall`` (grain-container). NaN where the scene has no such pair."""
    sc = result.scene
    pairs = {frozenset(i.between): i for i in sc.interactions}
    grains = sc.grains.material
    if grains is None:  # (materials per grain, from a file: the most common one)
        g = result.file[schema.particles(schema.GRAINS)]
        names = [x.decode() for x in g["species"].attrs["names"]]
        grains = names[int(np.bincount(g["species"][...]).argmax())] if g["species"].shape[0] else None
    roles = {"grains": grains, "wall": sc.container.material}
    if any(s.kind == "impact" for s in sc.stages):
        roles["projectile"] = result.impact_spec().material
    row = {}
    for role, other in roles.items():
        inter = pairs.get(frozenset((grains, other)))
        row[f"friction_{role}"] = inter.friction if inter else float("nan")
        row[f"rolling_friction_{role}"] = inter.rolling_friction if inter else float("nan")
    return row


def table(directory) -> list:
    """A results table (list of :func:`run_row` dicts) of every ``result.h5`` under ``directory`` (at any depth:
    a sweep's ``runs/`` and ``beds/``, several sweeps side by side; sorted by path). Runs without ``/results`` yet
    (still going, or killed) are left out. A missing ``directory`` raises ``FileNotFoundError``. (A list of dicts:
    ``pandas.DataFrame(table(d))`` makes a data frame of it where pandas is installed.)"""
    import pathlib

    if not pathlib.Path(directory).is_dir():
        raise FileNotFoundError(f"{directory}: no such folder of runs")
    rows = []
    for path in sorted(pathlib.Path(directory).glob("**/result.h5")):
        with open_result(path) as r:
            if r.results:
                rows.append(run_row(r))
    return rows
