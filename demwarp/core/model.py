"""The static model: materials, per-pair coefficient tables, walls, time step and kernel variant.

A :class:`Model` never changes during a run (docs/design.md §2). It is built from a validated scene and
its grains by :func:`build_model`, which also performs the checks that need both (a material pair
with no interaction, the time step against the Rayleigh time).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..errors import ConfigError

log = logging.getLogger(__name__)

#: Hard limit on Δt as a fraction of the smallest Rayleigh time. Above it the coupled tangential-
#: rotational mode of a study-like collision (ω_t Δt ≈ 0.34 at Δt = 0.096 T_R, docs/physics.md §8.3)
#: reaches ω_t Δt ≈ 1.8, close to velocity Verlet's limit of 2.
RAYLEIGH_FRACTION_LIMIT = 0.5
#: Above this fraction of the Rayleigh time the model warns (docs/design.md §3).
RAYLEIGH_FRACTION_WARN = 0.1
#: Fewer steps than this per Hertz contact time warns (docs/design.md §3).
MIN_STEPS_PER_CONTACT = 20


class RollingModel(IntEnum):
    """Rolling resistance (docs/physics.md §4); values match ``demwarp.kernels.contact.ROLLING_*``."""

    NONE = 0
    EPSD2 = 1
    CDT = 2


class WallKind(IntEnum):
    """Analytic wall primitives (docs/physics.md §5); values match ``demwarp.kernels.walls.WALL_*``."""

    PLANE = 0
    CYLINDER = 1


@dataclass(frozen=True)
class Wall:
    """One analytic wall: a plane through ``point`` with unit normal ``axis``, or a cylinder of
    ``radius`` [m] about the line through ``point`` along ``axis``, between ``span`` = (lo, hi) [m] along the axis
    from ``point`` (±inf: unbounded); ``material`` is an index."""

    kind: WallKind
    point: tuple
    axis: tuple
    radius: float
    material: int
    name: str
    span: tuple = (-math.inf, math.inf)

    def distance(self, x) -> np.ndarray:
        """Distance [m] of the centres x ((N, 3) [m], float64 on the host) to the wall's surface, either side (the
        host mirror of ``wall_distance`` in :mod:`demwarp.kernels.walls`)."""
        rel = np.asarray(x, dtype=np.float64) - np.asarray(self.point, dtype=np.float64)
        axis = np.asarray(self.axis, dtype=np.float64)
        along = rel @ axis
        if self.kind == WallKind.PLANE:
            return np.abs(along)
        radial = np.linalg.norm(rel - along[:, None] * axis, axis=1) - self.radius
        beyond = along - np.clip(along, *self.span)  # (beyond an end: the distance to the rim circle)
        return np.hypot(radial, beyond)


def floor_gap(walls, centres, radius) -> np.ndarray:
    """The gap [m] between spheres at ``centres`` ((N, 3) [m]) of ``radius`` [m] (scalar or (N,)) and the container's
    floor (the wall named ``floor``): negative where one presses into it; +inf for every sphere without a floor."""
    x = np.atleast_2d(np.asarray(centres, dtype=np.float64))
    floors = [w for w in walls if w.name == "floor"]
    if not floors:
        return np.full(len(x), np.inf)
    return floors[0].distance(x) - np.asarray(radius, dtype=np.float64)


def effective_modulus(e1, nu1, e2, nu2):
    """E* [Pa]: 1/E* = (1−ν₁²)/E₁ + (1−ν₂²)/E₂ (docs/physics.md §1.2)."""
    return 1.0 / ((1 - nu1 * nu1) / e1 + (1 - nu2 * nu2) / e2)


def effective_shear_modulus(e1, nu1, e2, nu2):
    """G* [Pa]: 1/G* = 2(2−ν₁)(1+ν₁)/E₁ + 2(2−ν₂)(1+ν₂)/E₂ (docs/physics.md §1.2)."""
    return 1.0 / (2 * (2 - nu1) * (1 + nu1) / e1 + 2 * (2 - nu2) * (1 + nu2) / e2)


def damping_beta(restitution):
    """β = ln e/√(ln²e + π²) ≤ 0 (docs/physics.md §1.2); 0 for e = 1."""
    le = math.log(restitution)
    return le / math.sqrt(le * le + math.pi * math.pi)


def rayleigh_time(radius, density, youngs_modulus, poisson_ratio):
    """Rayleigh time T_R = π r √(ρ/G)/(0.1631ν + 0.8766) [s], r the radius (docs/physics.md §8.1)."""
    g = youngs_modulus / (2 * (1 + poisson_ratio))
    return math.pi * radius * math.sqrt(density / g) / (0.1631 * poisson_ratio + 0.8766)


def hertz_time(m_eff, r_eff, e_eff, v):
    """Elastic Hertz contact duration t_c = 2.87 (m*²/(R* E*² v))^{1/5} [s] (docs/physics.md §8.2)."""
    return 2.87 * (m_eff * m_eff / (r_eff * e_eff * e_eff * v)) ** 0.2


@dataclass(frozen=True)
class Model:
    """Everything static about a run.

    Attributes:
        precision: "mixed", "float32" or "float64" (float64: the scalar of every device array and kernel; float32
            and mixed: float32, mixed with the positions' rounding residuals kept, see :mod:`demwarp.core.state`).
        material_names: material names; their index is the ``material`` of a grain or wall.
        pair_e, pair_g, pair_beta, pair_mu, pair_mu_r: (M, M) float64 tables of E* [Pa], G* [Pa], β,
            μ and μ_r for every material pair (0 where no interaction is given).
        pair_defined: (M, M) bool, where an interaction is given.
        walls: the analytic walls.
        gravity: [m/s²], 3 floats.
        time_step: Δt [s].
        rayleigh_time: smallest Rayleigh time over the grains [s].
        rolling_model: the rolling code compiled (NONE when every used μ_r is 0).
        friction: whether tangential code is compiled (False when every used μ is 0).
        limit_force, tangential_damping, cap_total, resist_torsion, keep_separated: runtime switches (docs/physics.md
            §11).
        skin: Verlet skin [m]; radius_max: largest grain radius [m].
        max_overlap_ratio: δ/min(R) that stops the run as unstable; max_speed [m/s]: a faster body is an explosion.
        pair_list: ``solver.pair_list``: ``full``, ``half`` or ``auto`` (see :func:`demwarp.core.list_settings.half_list`).
        contact_positions: ``solver.contact_positions`` (see :attr:`residual_contacts`).
        slot_layout: ``solver.slot_layout``: ``row``, ``column``, ``compact`` or ``auto`` (see
            :func:`demwarp.core.list_settings.resolved_layout`).
        body_contacts: ``solver.body_contacts``: ``inline``, ``apart`` or ``auto`` (see
            :func:`demwarp.core.list_settings.bodies_apart`).
    """

    precision: str
    material_names: tuple
    pair_e: np.ndarray
    pair_g: np.ndarray
    pair_beta: np.ndarray
    pair_mu: np.ndarray
    pair_mu_r: np.ndarray
    pair_defined: np.ndarray
    walls: tuple
    gravity: tuple
    time_step: float
    rayleigh_time: float
    rolling_model: RollingModel
    friction: bool
    limit_force: bool
    tangential_damping: bool
    cap_total: bool
    resist_torsion: bool
    keep_separated: bool
    skin: float
    radius_max: float
    max_overlap_ratio: float
    max_speed: float
    pair_list: str = "auto"
    slot_layout: str = "auto"
    contact_positions: str = "compensated"
    body_contacts: str = "auto"

    @property
    def residual_contacts(self) -> bool:
        """Whether the contact kernels take the positions' residuals in (the mixed precision, with
        ``contact_positions: compensated``): distances from x + x_lo instead of the float32 x."""
        return self.precision == "mixed" and self.contact_positions == "compensated"

    @property
    def material_count(self) -> int:
        return len(self.material_names)

    @property
    def variant(self) -> str:
        """A short description of the kernel variant compiled for this model."""
        parts = [self.precision, f"rolling={self.rolling_model.name.lower()}",
                 "friction" if self.friction else "frictionless", f"walls={len(self.walls)}"]
        return ", ".join(parts)


def container_walls(scene, material_names) -> tuple:
    """The walls of ``scene.container`` (floor z = 0, axis x = y = 0; docs/design.md §3)."""
    c = scene.container
    if c.shape == "none":
        return ()
    mat = material_names.index(c.material)
    floor = Wall(WallKind.PLANE, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.0, mat, "floor")
    if c.shape == "floor":
        return (floor,)
    if c.shape == "cylinder":
        span = (c.bottom, c.bottom + c.height) if c.height is not None else (-math.inf, math.inf)
        return (floor, Wall(WallKind.CYLINDER, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5 * c.diameter, mat, "cylinder",
                            span))
    lx, ly = c.size
    return (
        floor,
        Wall(WallKind.PLANE, (-0.5 * lx, 0.0, 0.0), (1.0, 0.0, 0.0), 0.0, mat, "x_min"),
        Wall(WallKind.PLANE, (0.5 * lx, 0.0, 0.0), (-1.0, 0.0, 0.0), 0.0, mat, "x_max"),
        Wall(WallKind.PLANE, (0.0, -0.5 * ly, 0.0), (0.0, 1.0, 0.0), 0.0, mat, "y_min"),
        Wall(WallKind.PLANE, (0.0, 0.5 * ly, 0.0), (0.0, -1.0, 0.0), 0.0, mat, "y_max"),
    )


@dataclass(frozen=True)
class StageNeeds:
    """What a run's stages add to its model, told by the pipeline (the model knows no stage): the friction μ and
    rolling friction μ_r that a stage puts in force for every pair (a settle's), and the materials of the projectiles
    that join the run (their pairs with the grains and walls must have an interaction)."""

    friction: tuple = ()
    rolling_friction: tuple = ()
    projectile_materials: tuple = ()


def build_model(scene, grains, *, radius_max=None, needs=StageNeeds()) -> Model:
    """Build the :class:`Model` of a validated scene and its grains (a :class:`demwarp.grainset.GrainSet`), with what
    its stages need (:class:`StageNeeds`, from :func:`demwarp.pipeline.stages.model_needs`).

    Raises ConfigError for a material pair that can touch but has no interaction, and for a time
    step above the stability limit; warns (logging) above 10 % of the Rayleigh time.
    """
    names = tuple(scene.materials)
    mats = [scene.materials[k] for k in names]
    tables = _pair_tables(scene, names, mats)
    walls = container_walls(scene, names)
    grain_mats = [int(k) for k in np.unique(grains.material)] if grains.count else []  # (sorted; np: 10^8 grains)
    used = _touching_pairs(scene, names, grains, grain_mats, walls, tables["defined"], needs.projectile_materials)
    # friction that a stage puts in force needs the code for it too
    friction = any(tables["mu"][a, b] > 0 for a, b in used) or any(mu > 0 for mu in needs.friction)
    rolling = RollingModel[scene.contact.rolling_model.upper()]
    if not (any(tables["mu_r"][a, b] > 0 for a, b in used) or any(mu > 0 for mu in needs.rolling_friction)):
        rolling = RollingModel.NONE
    dt, t_r = _time_step(scene, grains, grain_mats, mats)
    _warn_hertz_resolution(grains, mats, tables["e"], dt)
    if radius_max is None:  # (a resumed run passes the model's own, which a trim may have made stale)
        radius_max = float(np.max(grains.radius)) if grains.count else 0.0
    skin = scene.solver.skin if scene.solver.skin is not None else 0.5 * radius_max
    return Model(
        precision=scene.precision,
        material_names=names,
        pair_e=tables["e"], pair_g=tables["g"], pair_beta=tables["beta"], pair_mu=tables["mu"],
        pair_mu_r=tables["mu_r"], pair_defined=tables["defined"],
        walls=walls,
        gravity=tuple(scene.gravity),
        time_step=float(dt),
        rayleigh_time=float(t_r),
        rolling_model=rolling,
        friction=bool(friction),
        limit_force=scene.contact.limit_force,
        tangential_damping=scene.contact.tangential_damping,
        cap_total=scene.contact.friction_cap == "total",
        resist_torsion=scene.contact.torsion == "resisted",
        keep_separated=scene.contact.pair_history == "keep_until_rebuild",
        skin=float(skin),
        radius_max=radius_max,
        max_overlap_ratio=scene.solver.max_overlap_ratio,
        max_speed=scene.solver.max_speed,
        pair_list=scene.solver.pair_list,
        slot_layout=scene.solver.slot_layout,
        contact_positions=scene.solver.contact_positions,
        body_contacts=scene.solver.body_contacts,
    )


def _pair_tables(scene, names, mats) -> dict:
    """(M, M) tables of every material pair: E* and G* [Pa] (mixing, docs/physics.md §1.2), and of the pairs the
    scene's interactions give: β, μ, μ_r and ``defined``."""
    m = len(names)
    out = {k: np.zeros((m, m)) for k in ("e", "g", "beta", "mu", "mu_r")}
    out["defined"] = np.zeros((m, m), dtype=bool)
    for a in range(m):
        for b in range(m):
            ma, mb = mats[a], mats[b]
            out["e"][a, b] = effective_modulus(ma.youngs_modulus, ma.poisson_ratio, mb.youngs_modulus,
                                               mb.poisson_ratio)
            out["g"][a, b] = effective_shear_modulus(ma.youngs_modulus, ma.poisson_ratio,
                                                     mb.youngs_modulus, mb.poisson_ratio)
    for inter in scene.interactions:
        a, b = names.index(inter.between[0]), names.index(inter.between[1])
        for p, q in ((a, b), (b, a)):
            out["beta"][p, q] = damping_beta(inter.restitution)
            out["mu"][p, q] = inter.friction
            out["mu_r"][p, q] = inter.rolling_friction
            out["defined"][p, q] = True
    return out


def _touching_pairs(scene, names, grains, grain_mats, walls, defined, projectile_materials) -> list:
    """The material pairs that can touch (grains with grains, walls and the projectiles; the projectiles with the
    walls), sorted; ConfigError naming those without an interaction."""
    per_material = {a: int(np.sum(grains.material == a)) for a in grain_mats}
    touching = set()
    for a in grain_mats:
        for b in grain_mats:
            if a < b or (a == b and per_material[a] > 1):
                touching.add((a, b))
        for wall in walls:
            touching.add((min(a, wall.material), max(a, wall.material)))
    for material in projectile_materials:
        pm = names.index(material)
        for a in grain_mats:
            touching.add((min(a, pm), max(a, pm)))
        for wall in walls:
            touching.add((min(pm, wall.material), max(pm, wall.material)))
    missing = [(a, b) for a, b in sorted(touching) if not defined[a, b]]
    if missing:
        pairs = ", ".join(f"{names[a]}-{names[b]}" for a, b in missing)
        a, b = missing[0]
        raise ConfigError([(scene.line_of("interactions"),
                            (f"no interaction between {pairs}, which can touch "
                            f"(add - {{between: [{names[a]}, {names[b]}], restitution: …}})"))])
    return sorted(touching)


def _time_step(scene, grains, grain_mats, mats):
    """(Δt [s], the smallest Rayleigh time T_R [s] of the grains): the scene's step, checked against T_R."""
    t_r = math.inf
    for a in grain_mats:
        r_min = float(np.min(grains.radius[grains.material == a]))
        ma = mats[a]
        t_r = min(t_r, rayleigh_time(r_min, ma.density, ma.youngs_modulus, ma.poisson_ratio))
    if scene.time_step.seconds is not None:
        dt = scene.time_step.seconds
    else:
        if not math.isfinite(t_r):
            raise ConfigError([(scene.line_of("time_step"), "rayleigh_fraction needs grains; give time_step in s")])
        dt = scene.time_step.rayleigh_fraction * t_r
    if math.isfinite(t_r):
        frac = dt / t_r
        if frac > RAYLEIGH_FRACTION_LIMIT:
            raise ConfigError([(scene.line_of("time_step"),
                                (f"{dt:.3g} s is {frac:.2f} of the Rayleigh time {t_r:.3g} s, above the stability "
                                f"limit {RAYLEIGH_FRACTION_LIMIT}; use at most {RAYLEIGH_FRACTION_WARN * t_r:.3g} s"))])
        if frac > RAYLEIGH_FRACTION_WARN:
            log.warning("time_step %.3g s is %.1f %% of the Rayleigh time %.3g s (above %.0f %%)",
                        dt, 100 * frac, t_r, 100 * RAYLEIGH_FRACTION_WARN)
    return dt, t_r


def _warn_hertz_resolution(grains, mats, pair_e, dt):
    """Warn when a same-material grain collision at twice the fastest initial speed lasts < 20 steps."""
    if grains.count == 0:
        return
    speed = float(np.max(np.linalg.norm(grains.velocity, axis=1)))
    if speed <= 0:
        return
    k = int(np.argmin(grains.radius))
    r = float(grains.radius[k])
    a = int(grains.material[k])
    mass = mats[a].density * 4.0 / 3.0 * math.pi * r**3
    t_c = hertz_time(0.5 * mass, 0.5 * r, pair_e[a, a], 2 * speed)
    if t_c / dt < MIN_STEPS_PER_CONTACT:
        log.warning("a Hertz contact at %.3g m/s lasts %.3g s, only %.1f time steps (fewer than %d)",
                    2 * speed, t_c, t_c / dt, MIN_STEPS_PER_CONTACT)
