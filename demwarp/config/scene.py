"""The scene as frozen dataclasses: every key a scene file may hold, its unit and its default.

These classes are the only home of the defaults: the validator (:mod:`demwarp.config.validate`) reads a key's
default from its field here (:func:`default`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

#: the scene's ``precision`` names, the default first: ``mixed`` computes in float32 and keeps every position's
#: rounding residual (compensated drift, :mod:`demwarp.kernels.integrate`); ``float32`` and ``float64`` are plain
PRECISIONS = ("mixed", "float32", "float64")


@dataclass(frozen=True)
class Material:
    """A material: Young's modulus E [Pa], Poisson's ratio ν [-], density ρ [kg/m³] (docs/physics.md §1.1)."""

    name: str
    youngs_modulus: float
    poisson_ratio: float
    density: float


@dataclass(frozen=True)
class Interaction:
    """Coefficients of one unordered material pair: restitution e, friction μ, rolling friction μ_r."""

    between: tuple
    restitution: float
    friction: float = 0.0
    rolling_friction: float = 0.0


@dataclass(frozen=True)
class ContactOptions:
    """The ``contact:`` switches of docs/physics.md §11 (LIGGGHTS 3.8 defaults)."""

    rolling_model: str = "epsd2"
    limit_force: bool = False
    tangential_damping: bool = True
    friction_cap: str = "spring"
    pair_history: str = "zero_at_separation"
    torsion: str = "free"


@dataclass(frozen=True)
class Container:
    """Analytic walls: ``cylinder`` (floor z = 0 + cylinder about the z axis, ``height`` tall from ``bottom`` above
    the floor, or unbounded when None), ``box`` (floor + four planes), ``floor`` (the plane z = 0 alone) or ``none``.
    Lengths [m]."""

    shape: str = "none"
    diameter: float | None = None
    size: tuple | None = None
    material: str | None = None
    height: float | None = None
    bottom: float = 0.0


@dataclass(frozen=True)
class GrainSource:
    """Where the grains come from: a CSV ``file`` (columns x,y,z,radius[,material][,vx,vy,vz][,wx,wy,wz]),
    an ``inline`` list of grains (mappings with position, radius[, material, velocity, angular_velocity]),
    or a generated bed of ``count`` grains with ``diameters`` [m] drawn in proportion to ``weights``."""

    material: str | None = None
    file: str | None = None
    inline: tuple | None = None
    count: int | None = None
    diameters: tuple | None = None
    weights: tuple | None = None


@dataclass(frozen=True)
class TimeStep:
    """The time step: ``seconds`` [s], or ``rayleigh_fraction`` of the smallest Rayleigh time (docs/physics.md §8.1)."""

    seconds: float | None = None
    rayleigh_fraction: float | None = 0.1


@dataclass(frozen=True)
class SolverOptions:
    """Numerics: Verlet ``skin`` [m] (None: a quarter of the largest grain diameter), grain reordering every
    ``reorder_every`` rebuilds (0: never), ``block_steps`` steps between host checks, the overlap
    δ/min(R_i, R_j) above which the run is stopped as unstable, and ``max_speed`` [m/s]: a grain or projectile
    faster than this is an explosion (stops the run; the impacts of scenarios/paper stay below 5 m/s), and ``pair_list``:
    ``full`` (every pair in both grains' rows), ``half`` (once, the reaction added to the partner) or ``auto``
    (half: the fastest on the CPU and on an H100), and ``slot_layout``: ``row`` (a grain's slots side by side), ``column``
    (slot k of every grain side by side: a GPU warp reads them in one sweep), ``compact`` (each row as wide as its own
    count plus 2 slots, laid out anew before every block: the least memory) or ``auto`` (row on the CPU, column on
    CUDA), ``contact_positions`` (the mixed precision only): ``compensated`` (contact distances from
    x + x_lo, the positions with their residuals) or ``rounded`` (from the float32 positions alone), and
    ``body_contacts``: the walls' and projectiles' contacts ``inline`` in the grain force kernel, ``apart`` in a
    second kernel (the same sums, see :func:`demwarp.core.list_settings.bodies_apart`), or ``auto`` (apart on CUDA, inline on the CPU)."""

    skin: float | None = None
    reorder_every: int = 20
    block_steps: int = 200
    max_overlap_ratio: float = 0.5
    max_speed: float = 100.0
    pair_list: str = "auto"
    slot_layout: str = "auto"
    contact_positions: str = "compensated"
    body_contacts: str = "auto"


@dataclass(frozen=True)
class StageRun:
    """``run``: plain integration for ``time`` [s] (or a number of ``steps``)."""

    kind = "run"
    time: float | None = None
    steps: int | None = None


@dataclass(frozen=True)
class StageSettle:
    """``settle``: fall under gravity until the kinetic energy per grain is below ``kinetic_energy_per_grain``
    [J] (checked every ``check_every`` [s]) or ``max_time`` [s] has passed. ``friction`` and
    ``rolling_friction``, when given, replace μ and μ_r of every interaction during this stage (how the beds of
    scenarios/paper set their packing fraction, docs/study/full_scale.md). ``energy``: the kinetic energy the test
    reads, ``total`` or ``translational`` (a heap whose floor grains spin about z without twisting resistance, whose
    rotational energy never decays, comes to rest by it)."""

    kind = "settle"
    max_time: float = 1.0
    kinetic_energy_per_grain: float = 1.0e-10
    check_every: float = 0.005
    friction: float | None = None
    rolling_friction: float | None = None
    energy: str = "total"


@dataclass(frozen=True)
class StageTrim:
    """``trim``: delete the grains above the lowest height that gives a flat surface: the minimum over the
    columns of a grid of cells ``cell`` [m] wide (None: 2 largest diameters) of the top of the highest
    grain in each column, over the columns farther than ``wall_margin`` [m] (None: 1 largest diameter)
    from the side walls."""

    kind = "trim"
    cell: float | None = None
    wall_margin: float | None = None


@dataclass(frozen=True)
class StageRelax:
    """``relax``: run for ``time`` [s] with the scene's own friction."""

    kind = "relax"
    time: float = 0.02


@dataclass(frozen=True)
class StageMoveWall:
    """``move_wall``: the container's wall ``wall`` (``cylinder``, ``floor``, ``x_min`` …) moves at ``velocity``
    [m/s] for ``time`` [s] while the grains run (a lifted cylinder, a pushed plate), then stops there, or is removed
    with ``remove`` (``velocity`` zero and ``remove``: the wall is taken away at once, a column's release)."""

    kind = "move_wall"
    wall: str = "cylinder"
    velocity: tuple = (0.0, 0.0, 0.0)
    time: float = 0.0
    remove: bool = False


@dataclass(frozen=True)
class StageGlue:
    """``glue``: fix the grains whose centre is below ``below`` [m] (z), or above ``above`` [m], or those the grains
    file ``marked`` (its ``glued`` column nonzero), where they are: they keep their place, touch as grains do and
    move no more (zero velocity, infinite mass and inertia to the integrator; LIGGGHTS' ``fix freeze``): a rough
    base, or a hopper's grains held until a ``pour``."""

    kind = "glue"
    below: float | None = None
    above: float | None = None
    marked: bool = False


@dataclass(frozen=True)
class StagePour:
    """``pour``: the glued grains whose centre is above ``above`` [m] are let go at ``rate`` [grains/s], the lowest
    first, each at ``velocity`` [m/s], while the grains run for ``time`` [s] (a pour from a hopper region: the grains
    wait there on a lattice, glued, and fall in turn)."""

    kind = "pour"
    above: float = 0.0
    rate: float = 1.0e4
    time: float = 0.1
    velocity: tuple = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class StageHeap:
    """``heap``: measure the heap on the floor (:func:`demwarp.analysis.angle_of_repose`): its angle of repose [°]
    from a fit of the flank between ``low`` and ``high`` of its height in each of ``sectors`` sectors about the
    highest column, and atan(H/R), on columns ``cell`` [m] wide (None: one largest diameter), into ``/results``."""

    kind = "heap"
    sectors: int = 8
    low: float = 0.2
    high: float = 0.8
    cell: float | None = None


@dataclass(frozen=True)
class ProjectileSpec:
    """The projectile of an ``impact``: ``material``, ``diameter`` [m], ``drop_height`` h [m] (its bottom above
    the surface at release; it starts just above the grains with V_p = sqrt(2 g h)), its spin: a vector
    ``spin`` [rad/s], or ``spin_ratio`` K_ω/K_v about the unit ``spin_axis`` (docs/physics.md §12.1), and the
    ``position`` (x, y) [m] of the impact point (default the container's axis; the crater is measured about it)."""

    material: str
    diameter: float
    drop_height: float
    spin: tuple = (0.0, 0.0, 0.0)
    spin_ratio: float | None = None
    spin_axis: tuple = (0.0, 0.0, 1.0)
    position: tuple = (0.0, 0.0)


@dataclass(frozen=True)
class StageImpact:
    """``impact``: drop the projectile; the stage ends after ``duration`` [s] or once the projectile has
    touched the bed and its speed stayed below ``rest_speed`` [m/s] for ``rest_time`` [s]."""

    kind = "impact"
    projectile: ProjectileSpec
    duration: float = 0.1
    rest_speed: float = 1.0e-3
    rest_time: float = 0.005


@dataclass(frozen=True)
class Output:
    """Where and how often results are written: ``snapshot_every`` [s] of simulated time between grain
    snapshots (0: only the first and last), ``observables_every`` [steps] between scalar samples,
    ``checkpoint_every`` [s] of wall time between checkpoints (0: only at the end of each stage and on
    interruption), ``projectile_every`` [steps] between projectile samples, ``vtk``: VTK files for ParaView
    beside the HDF5 (every snapshot), ``author``: the name in ``result.h5``'s ``/h5md/author`` (None: the user's
    name from the account, see :func:`demwarp.io.h5md.default_author`). ``directory`` None: ``runs/<scene name>``; relative to the scene file's folder,
    as every path in a scene (``grains.file`` too)."""

    directory: str | None = None
    snapshot_every: float = 0.0
    observables_every: int = 100
    checkpoint_every: float = 600.0
    projectile_every: int = 1
    vtk: bool = True
    author: str | None = None


@dataclass(frozen=True, kw_only=True)
class Scene:
    """A validated scene (docs/design.md §6). ``base_dir`` resolves relative file names."""

    name: str = "scene"
    device: str = "auto"
    precision: str = PRECISIONS[0]
    seed: int = 1
    gravity: tuple = (0.0, 0.0, -9.81)
    time_step: TimeStep
    materials: dict
    interactions: tuple
    contact: ContactOptions
    container: Container
    grains: GrainSource
    solver: SolverOptions
    stages: tuple
    output: Output
    base_dir: str = "."
    source: str = "<scene>"
    lines: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def output_directory(self):
        """``output.directory`` as a path: relative to the scene file's folder, as every path of a scene is."""
        from pathlib import Path

        d = Path(self.output.directory)
        return d if d.is_absolute() else Path(self.base_dir) / d

    def line_of(self, dotted: str):
        """The ``file:line: key`` location of a dotted key, for error messages of later checks."""
        line = self.lines.get(dotted)
        return f"{self.source}:{line}: {dotted}" if line else f"{self.source}: {dotted}"


STAGE_KINDS = {"run": StageRun, "settle": StageSettle, "trim": StageTrim, "relax": StageRelax,
               "impact": StageImpact, "move_wall": StageMoveWall, "glue": StageGlue, "pour": StagePour, "heap": StageHeap}


def default(cls, name: str):
    """The default of field ``name`` of the dataclass ``cls`` (the one place a scene default is written)."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            if f.default is not dataclasses.MISSING:
                return f.default
            if f.default_factory is not dataclasses.MISSING:
                return f.default_factory()
            raise KeyError(f"{cls.__name__}.{name} has no default")
    raise KeyError(f"{cls.__name__} has no field {name}")


def field_names(cls) -> tuple:
    """The keys a scene mapping of ``cls`` may hold (its fields)."""
    return tuple(f.name for f in dataclasses.fields(cls))
