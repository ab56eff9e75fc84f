"""Reading finished (or running) runs, and what is derived from them: the projectile's trajectory from its first
contact, and results tables over folders of runs. The raw reading is :mod:`demwarp.io.reader` (the schema alone);
the measures are :mod:`demwarp.analysis`.

    from demwarp import results
    with results.open_result("runs/impact-small") as r:    # a run directory or its result.h5
        print(r.results)                                    # /results: δ, t_c, a_peak, D_c, φ, ...
        traj = r.trajectory()                               # from the first contact: time, depth y, V_y, a_y
    table = results.table("runs")                           # one row per finished run: parameters + /results
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import analysis
from .io import reader, schema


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


class Result(reader.Result):
    """An open ``result.h5`` (read-only; :class:`demwarp.io.reader.Result`) with its derived quantities."""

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



def open_result(path) -> Result:
    """Open a run's ``result.h5`` (a path to the file or to the run's directory)."""
    return reader.open_result(path, cls=Result)


def run_row(result: Result) -> dict:
    """One row of a results table: the run's name and directory, its impact parameters (drop height h,
    projectile diameter, V_p, spin ω, K_ω/K_v, spin axis label), the grain count (of the last bed, after a trim)
    and the precision, the restitution and friction of each material
    pair, each material's E, ν and ρ, and every ``/results`` measure, plus the revolution angle α about the spin
    axis."""
    sc = result.scene
    row = {"name": sc.name, "run": str(__import__("pathlib").Path(result.path).parent),
           "device_name": str(result.file["h5md/creator"].attrs.get("device", "")),
           "grain_count": int(result.file[schema.particles(schema.GRAINS)]["radius"].shape[0]),
           "precision": sc.precision}
    for inter in sc.interactions:
        a, b = inter.between
        row[f"restitution_{a}_{b}"] = inter.restitution
        row[f"friction_{a}_{b}"] = inter.friction
        row[f"rolling_friction_{a}_{b}"] = inter.rolling_friction
    for name, mat in sc.materials.items():
        row[f"youngs_modulus_{name}"] = mat.youngs_modulus
        row[f"poisson_ratio_{name}"] = mat.poisson_ratio
        row[f"density_{name}"] = mat.density
    row.update(_pairs_by_role(result))
    row.update(result.results)
    if any(s.kind == "impact" for s in sc.stages):
        spec = result.impact_spec()
        v_p, omega = analysis.impact_velocity(spec, result.gravity)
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


def _pairs_by_role(result: Result) -> dict:
    """The restitution and friction of each pair by the roles of its bodies, whatever the materials are named:
    ``restitution_grains``, ``friction_grains`` and ``rolling_friction_grains`` (grain-grain), ``..._projectile``
    (grain-projectile, for a run with an impact) and ``..._wall`` (grain-container), and the material of each role
    (``youngs_modulus_<role>`` [Pa], ``poisson_ratio_<role>``, ``density_<role>`` [kg/m³]). NaN where the scene
    has no such pair."""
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
        row[f"restitution_{role}"] = inter.restitution if inter else float("nan")
        row[f"friction_{role}"] = inter.friction if inter else float("nan")
        row[f"rolling_friction_{role}"] = inter.rolling_friction if inter else float("nan")
        mat = sc.materials.get(other) if other is not None else None
        for key in ("youngs_modulus", "poisson_ratio", "density"):
            row[f"{key}_{role}"] = getattr(mat, key) if mat else float("nan")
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


__all__ = ["Result", "Trajectory", "open_result", "run_row", "table"]
