"""Scene files: YAML → validated, frozen dataclasses (DESIGN §6, style.md §Code 9).

Loading runs in two passes, as style.md asks: the YAML is read with line numbers and the YAML 1.2
float rule (stock PyYAML reads ``1e-6`` as a string), ``--set`` overrides are applied to the raw
tree, and then every key is checked for structure and meaning. All problems are collected; each
names its dotted key and, where known, the file line. Unknown keys get a "did you mean".

Addressing stages with ``--set``: ``stages.<kind>.<key>`` picks the only stage of that kind;
when a kind appears more than once use ``stages.<kind>#<k>.<key>`` (k-th of that kind, from 1)
or ``stages.<index>.<key>`` (position in the list, from 0).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from .errors import ConfigError

#: the scene's ``precision`` names, the default first: ``mixed`` computes in float32 and keeps every position's
#: rounding residual (compensated drift, :mod:`demwarp.kernels.integrate`); ``float32`` and ``float64`` are plain
PRECISIONS = ("mixed", "float32", "float64")

# --------------------------------------------------------------------------------------------
# YAML with line numbers and YAML 1.2 floats


class LineDict(dict):
    """A mapping read from YAML; ``key_lines[key]`` is the 1-based line of each key."""

    def __init__(self, *args, line=None, **kwargs):
        super().__init__(*args, **kwargs)
        self.line = line
        self.key_lines = {}


class LineList(list):
    """A sequence read from YAML; ``item_lines[i]`` is the 1-based line of each item."""

    def __init__(self, *args, line=None, **kwargs):
        super().__init__(*args, **kwargs)
        self.line = line
        self.item_lines = []


_FLOAT_12 = re.compile(
    r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)
_INT_12 = re.compile(r"^[-+]?[0-9]+$")


class _Loader(yaml.SafeLoader):
    """SafeLoader with the YAML 1.2 core-schema float rule and line-tracking containers."""


_BOOL_12 = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")

# replace YAML 1.1's float, int and bool resolvers by the YAML 1.2 core schema's
# (1.1 reads 1e-6 as a string, 1_000 as an int and `on`/`yes` as booleans)
_REPLACED = {"tag:yaml.org,2002:float", "tag:yaml.org,2002:int", "tag:yaml.org,2002:bool"}
_Loader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag not in _REPLACED]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.copy().items()
}
_Loader.add_implicit_resolver("tag:yaml.org,2002:bool", _BOOL_12, list("tTfF"))
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+0123456789."))


def _construct_float(loader, node):
    # the 1.2 float pattern also matches plain integers: those stay ints
    text = loader.construct_scalar(node)
    if _INT_12.match(text):
        return int(text)
    low = text.lower()
    if low.endswith(".inf"):
        return -math.inf if low.startswith("-") else math.inf
    if low == ".nan":
        return math.nan
    return float(text)


def _construct_mapping(loader, node):
    out = LineDict(line=node.start_mark.line + 1)
    loader.flatten_mapping(node)
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, str):
            key = str(key)
        if key in out:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key '{key}'", key_node.start_mark
            )
        out[key] = loader.construct_object(value_node, deep=True)
        out.key_lines[key] = key_node.start_mark.line + 1
    return out


def _construct_sequence(loader, node):
    out = LineList(line=node.start_mark.line + 1)
    for item in node.value:
        out.append(loader.construct_object(item, deep=True))
        out.item_lines.append(item.start_mark.line + 1)
    return out


_Loader.add_constructor("tag:yaml.org,2002:float", _construct_float)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def load_yaml(text: str, source: str = "<scene>"):
    """Parse YAML text (YAML 1.2 floats, line numbers kept). Raises ConfigError naming the line."""
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{source}:{mark.line + 1}" if mark else source
        raise ConfigError([(where, f"YAML syntax error: {exc.problem or exc}")]) from None
    except yaml.YAMLError as exc:
        raise ConfigError([(source, f"YAML error: {exc}")]) from None


def parse_scalar(text: str):
    """Parse a ``--set`` value as a YAML 1.2 scalar or list (``1e-6`` is a float, ``[1, 2]`` a list)."""
    value = load_yaml(text, "--set")
    return value


# --------------------------------------------------------------------------------------------
# The scene as frozen dataclasses


@dataclass(frozen=True)
class Material:
    """A material: Young's modulus E [Pa], Poisson's ratio ν [-], density ρ [kg/m³] (physics.md §1.1)."""

    name: str
    youngs_modulus: float
    poisson_ratio: float
    density: float


@dataclass(frozen=True)
class Interaction:
    """Coefficients of one unordered material pair: restitution e, friction μ, rolling friction μ_r."""

    between: tuple
    restitution: float
    friction: float
    rolling_friction: float


@dataclass(frozen=True)
class ContactOptions:
    """The ``contact:`` switches of physics.md §11 (LIGGGHTS 3.8 defaults)."""

    rolling_model: str = "epsd2"
    limit_force: bool = False
    tangential_damping: bool = True
    friction_cap: str = "spring"
    pair_history: str = "zero_at_separation"


@dataclass(frozen=True)
class Container:
    """Analytic walls: ``cylinder`` (floor z = 0 + cylinder about the z axis), ``box`` (floor + four
    planes), ``floor`` (the plane z = 0 alone) or ``none``. Lengths [m]."""

    shape: str = "none"
    diameter: float | None = None
    size: tuple | None = None
    material: str | None = None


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
    """The time step: ``seconds`` [s], or ``rayleigh_fraction`` of the smallest Rayleigh time (physics.md §8.1)."""

    seconds: float | None = None
    rayleigh_fraction: float | None = None


@dataclass(frozen=True)
class SolverOptions:
    """Numerics: Verlet ``skin`` [m] (None: a quarter of the largest grain diameter), grain reordering every
    ``reorder_every`` rebuilds (0: never), ``block_steps`` steps between host checks, the overlap
    δ/min(R_i, R_j) above which the run is stopped as unstable, and ``max_speed`` [m/s]: a grain or projectile
    faster than this is an explosion (stops the run; the study's impacts stay below 5 m/s), and ``pair_list``:
    ``full`` (every pair in both grains' rows), ``half`` (once, the reaction added to the partner) or ``auto``
    (half: the fastest on the CPU and on an H100), and ``slot_layout``: ``row`` (a grain's slots side by side), ``column``
    (slot k of every grain side by side: a GPU warp reads them in one sweep) or ``auto`` (row on the CPU,
    column on CUDA), and ``contact_positions`` (the mixed precision only): ``compensated`` (contact distances from
    x + x_lo, the positions with their residuals) or ``rounded`` (from the float32 positions alone)."""

    skin: float | None = None
    reorder_every: int = 20
    block_steps: int = 200
    max_overlap_ratio: float = 0.5
    max_speed: float = 100.0
    pair_list: str = "auto"
    slot_layout: str = "auto"
    contact_positions: str = "compensated"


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
    ``rolling_friction``, when given, replace μ and μ_r of every interaction during this stage (the study
    controlled the packing fraction so)."""

    kind = "settle"
    max_time: float = 1.0
    kinetic_energy_per_grain: float = 1.0e-10
    check_every: float = 0.005
    friction: float | None = None
    rolling_friction: float | None = None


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
class ProjectileSpec:
    """The projectile of an ``impact``: ``material``, ``diameter`` [m], ``drop_height`` h [m] (its bottom above
    the surface at release; it starts just above the grains with V_p = sqrt(2 g h)), its spin: a vector
    ``spin`` [rad/s], or ``spin_ratio`` K_ω/K_v about the unit ``spin_axis`` (physics.md §12.1), and the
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
    beside the HDF5 (every snapshot)."""

    directory: str = "runs/scene"
    snapshot_every: float = 0.0
    observables_every: int = 100
    checkpoint_every: float = 600.0
    projectile_every: int = 1
    vtk: bool = True


@dataclass(frozen=True)
class Scene:
    """A validated scene (DESIGN §6). ``base_dir`` resolves relative file names."""

    name: str
    device: str
    precision: str
    seed: int
    gravity: tuple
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

    def line_of(self, dotted: str):
        """The ``file:line: key`` location of a dotted key, for error messages of later checks."""
        line = self.lines.get(dotted)
        return f"{self.source}:{line}: {dotted}" if line else f"{self.source}: {dotted}"


STAGE_KINDS = {"run": StageRun, "settle": StageSettle, "trim": StageTrim, "relax": StageRelax,
               "impact": StageImpact}

# --------------------------------------------------------------------------------------------
# validation


class _Check:
    """Collects problems while reading a raw YAML tree; remembers the line of every dotted key."""

    def __init__(self, source):
        self.source = source
        self.problems = []
        self.lines = {}

    def fail(self, path, line, message):
        """Record a problem at dotted ``path``, unless one was found at that key or above it already (one cause
        gives one line: a missing or malformed mapping does not also report each of its keys)."""
        failed = getattr(self, "_failed", None)
        if failed is None:
            failed = self._failed = []
        if any(path == f or path.startswith((f + ".", f + "[")) for f in failed if f):
            return
        failed.append(path)
        where = f"{self.source}:{line}: {path}" if line else f"{self.source}: {path}"
        self.problems.append((where, message))

    def mapping(self, value, path, line, allowed, required=()):
        """Check that ``value`` is a mapping with only ``allowed`` keys (None: any) and every ``required`` one."""
        if value is None:
            if required and path:
                self.fail(path, line, f"required key is missing (a mapping with {', '.join(required)})")
                return None
            value = LineDict(line=line)
        if not isinstance(value, dict):
            self.fail(path, line, f"must be a mapping, got {_kind(value)}")
            return None
        for key in value:
            sub = f"{path}.{key}" if path else key
            kline = getattr(value, "key_lines", {}).get(key, line)
            self.lines[sub] = kline
            if allowed is not None and key not in allowed:
                hint = difflib.get_close_matches(key, list(allowed), n=1)
                extra = f"; did you mean '{hint[0]}'?" if hint else f"; known keys: {', '.join(sorted(allowed))}"
                self.fail(sub, kline, f"unknown key{extra}")
        for key in required:
            if key not in value:
                self.fail(f"{path}.{key}" if path else key, getattr(value, "line", line), "required key is missing")
        return value

    def line(self, container, key, default):
        if isinstance(container, LineDict):
            return container.key_lines.get(key, container.line)
        if isinstance(container, LineList) and isinstance(key, int) and key < len(container.item_lines):
            return container.item_lines[key]
        return default

    def number(self, d, key, path, default, *, integer=False, lo=None, hi=None, lo_open=False, hi_open=False,
               allow_none=False):
        """Read a number from mapping ``d`` with range checks ([lo, hi], open ends as asked)."""
        sub = f"{path}.{key}" if path else key
        line = self.line(d, key, getattr(d, "line", None))
        if d is None or key not in d:
            return default
        v = d[key]
        if v is None and allow_none:
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)) or (integer and not isinstance(v, int)):
            want = "an integer" if integer else "a number"
            self.fail(sub, line, f"must be {want}, got {_kind(v)} {v!r}")
            return default
        if not math.isfinite(v):
            self.fail(sub, line, f"must be finite, got {v}")
            return default
        bad = (lo is not None and (v <= lo if lo_open else v < lo)) or (
            hi is not None and (v >= hi if hi_open else v > hi)
        )
        if bad:
            lo_s = "" if lo is None else ("(" if lo_open else "[") + f"{lo:g}"
            hi_s = "" if hi is None else f"{hi:g}" + (")" if hi_open else "]")
            rng = f"in {lo_s}, {hi_s}" if lo is not None and hi is not None else (
                f"{'>' if lo_open else '≥'} {lo:g}" if lo is not None else f"{'<' if hi_open else '≤'} {hi:g}"
            )
            self.fail(sub, line, f"must be {rng}, got {v:g}")
            return default
        return int(v) if integer else float(v)

    def choice(self, d, key, path, default, choices):
        sub = f"{path}.{key}" if path else key
        if d is None or key not in d:
            return default
        v = d[key]
        if not isinstance(v, str) or v not in choices:
            hint = difflib.get_close_matches(str(v), list(choices), n=1)
            extra = f"; did you mean '{hint[0]}'?" if hint else ""
            self.fail(sub, self.line(d, key, None), f"must be one of {', '.join(choices)}, got {v!r}{extra}")
            return default
        return v

    def boolean(self, d, key, path, default):
        sub = f"{path}.{key}" if path else key
        if d is None or key not in d:
            return default
        v = d[key]
        if not isinstance(v, bool):
            self.fail(sub, self.line(d, key, None), f"must be true or false, got {v!r}")
            return default
        return v

    def string(self, d, key, path, default):
        sub = f"{path}.{key}" if path else key
        if d is None or key not in d:
            return default
        v = d[key]
        if v is None:
            return default
        if not isinstance(v, str):
            self.fail(sub, self.line(d, key, None), f"must be a string, got {_kind(v)} {v!r}")
            return default
        return v

    def vector(self, d, key, path, default, length=3):
        sub = f"{path}.{key}" if path else key
        if d is None or key not in d:
            return default
        v = d[key]
        line = self.line(d, key, None)
        ok = isinstance(v, list) and len(v) == length and all(
            isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c) for c in v
        )
        if not ok:
            self.fail(sub, line, f"must be a list of {length} finite numbers, got {v!r}")
            return default
        return tuple(float(c) for c in v)


def _impact(c, bd, path, line, material_name):
    """Read an ``impact`` stage body."""
    ppath = f"{path}.projectile"
    pline = c.line(bd, "projectile", line) if bd is not None else line
    pd = c.mapping((bd or {}).get("projectile"), ppath, pline,
                   ("material", "diameter", "drop_height", "spin", "position"),
                   required=("material", "diameter", "drop_height"))
    spin, ratio, axis = (0.0, 0.0, 0.0), None, (0.0, 0.0, 1.0)
    if pd is not None and isinstance(pd.get("spin"), dict):
        sd = c.mapping(pd["spin"], f"{ppath}.spin", c.line(pd, "spin", pline), ("ratio", "axis"), required=("ratio",))
        ratio = c.number(sd, "ratio", f"{ppath}.spin", 0.0, lo=0.0)
        axis = c.vector(sd, "axis", f"{ppath}.spin", (0.0, 0.0, 1.0))
        norm = math.sqrt(sum(a * a for a in axis))
        if norm == 0:
            c.fail(f"{ppath}.spin.axis", c.line(sd, "axis", pline), "must not be zero")
        else:
            axis = tuple(a / norm for a in axis)
    elif pd is not None:
        spin = c.vector(pd, "spin", ppath, (0.0, 0.0, 0.0))
    proj = ProjectileSpec(
        material=material_name(pd, "material", ppath, None, required=pd is not None) if pd is not None else "?",
        diameter=c.number(pd, "diameter", ppath, 0.01, lo=0.0, lo_open=True),
        drop_height=c.number(pd, "drop_height", ppath, 0.1, lo=0.0),
        spin=spin, spin_ratio=ratio, spin_axis=axis,
        position=c.vector(pd, "position", ppath, (0.0, 0.0), length=2),
    )
    return StageImpact(
        projectile=proj,
        duration=c.number(bd, "duration", path, 0.1, lo=0.0, lo_open=True),
        rest_speed=c.number(bd, "rest_speed", path, 1e-3, lo=0.0, lo_open=True),
        rest_time=c.number(bd, "rest_time", path, 0.005, lo=0.0),
    )


def _positive_list(c, d, key, path, default, *, strict):
    """A non-empty list of numbers, each > 0 (``strict``) or ≥ 0."""
    sub = f"{path}.{key}"
    if key not in d:
        if strict:
            c.fail(sub, getattr(d, "line", None), "required key is missing")
            return None
        return default
    v = d[key]
    ok = isinstance(v, list) and v and all(
        isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and (x > 0 if strict else x >= 0)
        for x in v)
    if not ok:
        c.fail(sub, c.line(d, key, None), f"must be a non-empty list of numbers {'> 0' if strict else '≥ 0'}, got {v!r}")
        return None
    return tuple(float(x) for x in v)


def _kind(v):
    if v is None:
        return "nothing"
    return {dict: "a mapping", LineDict: "a mapping", list: "a list", LineList: "a list", str: "a string",
            bool: "a boolean", int: "an integer", float: "a number"}.get(type(v), type(v).__name__)


_TOP_KEYS = ("name", "device", "precision", "seed", "gravity", "time_step", "materials", "interactions",
             "contact", "container", "grains", "solver", "stages", "output")


def validate(raw, source="<scene>", base_dir=".") -> Scene:
    """Validate a raw YAML tree into a :class:`Scene`; raises ConfigError listing every problem."""
    c = _Check(source)
    top = c.mapping(raw, "", 1, _TOP_KEYS, required=("materials", "stages"))
    if top is None:
        raise ConfigError(c.problems)

    name = c.string(top, "name", "", "scene")
    device = c.string(top, "device", "", "auto")
    if not re.fullmatch(r"auto|cpu|cuda(:\d+)?", device):
        c.fail("device", c.line(top, "device", None), f"must be auto, cpu, cuda or cuda:N, got {device!r}")
    precision = c.choice(top, "precision", "", PRECISIONS[0], PRECISIONS)
    seed = c.number(top, "seed", "", 1, integer=True, lo=0)
    gravity = c.vector(top, "gravity", "", (0.0, 0.0, -9.81))

    # time step
    ts_raw = top.get("time_step", {"rayleigh_fraction": 0.1})
    if isinstance(ts_raw, dict):
        c.mapping(ts_raw, "time_step", c.line(top, "time_step", None), ("rayleigh_fraction",),
                  required=("rayleigh_fraction",))
        time_step = TimeStep(rayleigh_fraction=c.number(ts_raw, "rayleigh_fraction", "time_step", 0.1,
                                                        lo=0.0, lo_open=True))
    else:
        time_step = TimeStep(seconds=c.number(top, "time_step", "", 1e-6, lo=0.0, lo_open=True))

    # materials
    materials = {}
    mats_raw = c.mapping(top.get("materials"), "materials", c.line(top, "materials", None), None)
    if isinstance(mats_raw, dict):
        if not mats_raw:
            c.fail("materials", c.line(top, "materials", None), "needs at least one material")
        for mname, m in mats_raw.items():
            path = f"materials.{mname}"
            mline = c.line(mats_raw, mname, None)
            md = c.mapping(m, path, mline, ("youngs_modulus", "poisson_ratio", "density"),
                           required=("youngs_modulus", "poisson_ratio", "density"))
            if md is None:
                continue
            materials[mname] = Material(
                name=mname,
                youngs_modulus=c.number(md, "youngs_modulus", path, 1.0, lo=0.0, lo_open=True),
                poisson_ratio=c.number(md, "poisson_ratio", path, 0.3, lo=0.0, hi=0.5, hi_open=True),
                density=c.number(md, "density", path, 1.0, lo=0.0, lo_open=True),
            )

    def material_name(d, key, path, default=None, required=False):
        v = c.string(d, key, path, default)
        if v is None:
            if required:
                c.fail(f"{path}.{key}", getattr(d, "line", None), "required key is missing")
            return None
        if materials and v not in materials and isinstance(mats_raw, dict) and v not in mats_raw:
            hint = difflib.get_close_matches(v, list(materials), n=1)
            extra = f"; did you mean '{hint[0]}'?" if hint else f"; defined: {', '.join(materials)}"
            c.fail(f"{path}.{key}", c.line(d, key, None), f"unknown material '{v}'{extra}")
        return v

    # interactions
    interactions = []
    inter_raw = top.get("interactions", [])
    iline = c.line(top, "interactions", None)
    if "interactions" not in top:
        c.fail("interactions", iline, "required key is missing (a list of material pairs: "
                                      "- {between: [a, b], restitution: …, friction: …, rolling_friction: …})")
    elif not isinstance(inter_raw, list):
        c.fail("interactions", iline, f"must be a list of pairs, got {_kind(inter_raw)}")
        inter_raw = []
    seen_pairs = {}
    for k, item in enumerate(inter_raw):
        path = f"interactions[{k}]"
        line = c.line(inter_raw, k, iline)
        d = c.mapping(item, path, line, ("between", "restitution", "friction", "rolling_friction"),
                      required=("between", "restitution"))
        if d is None:
            continue
        between = d.get("between")
        if not (isinstance(between, list) and len(between) == 2 and all(isinstance(b, str) for b in between)):
            c.fail(f"{path}.between", c.line(d, "between", line), f"must be a list of two material names, got {between!r}")
            between = None
        else:
            for b in between:
                if materials and b not in materials and isinstance(mats_raw, dict) and b not in mats_raw:
                    hint = difflib.get_close_matches(b, list(materials), n=1)
                    extra = f"; did you mean '{hint[0]}'?" if hint else ""
                    c.fail(f"{path}.between", c.line(d, "between", line), f"unknown material '{b}'{extra}")
            key = tuple(sorted(between))
            if key in seen_pairs:
                c.fail(f"{path}.between", c.line(d, "between", line),
                       f"pair {key[0]}-{key[1]} is already given in interactions[{seen_pairs[key]}]")
            seen_pairs[key] = k
        interactions.append(Interaction(
            between=tuple(between) if between else ("?", "?"),
            restitution=c.number(d, "restitution", path, 0.5, lo=0.05, hi=1.0, lo_open=True),
            friction=c.number(d, "friction", path, 0.0, lo=0.0),
            rolling_friction=c.number(d, "rolling_friction", path, 0.0, lo=0.0),
        ))

    # contact options
    cd = c.mapping(top.get("contact"), "contact", c.line(top, "contact", None),
                   tuple(f.name for f in dataclasses.fields(ContactOptions)))
    contact = ContactOptions(
        rolling_model=c.choice(cd, "rolling_model", "contact", "epsd2", ("epsd2", "cdt", "none")),
        limit_force=c.boolean(cd, "limit_force", "contact", False),
        tangential_damping=c.boolean(cd, "tangential_damping", "contact", True),
        friction_cap=c.choice(cd, "friction_cap", "contact", "spring", ("spring", "total")),
        pair_history=c.choice(cd, "pair_history", "contact", "zero_at_separation",
                              ("zero_at_separation", "keep_until_rebuild")),
    )

    # container
    kd = c.mapping(top.get("container"), "container", c.line(top, "container", None),
                   ("shape", "diameter", "size", "material"))
    shape = c.choice(kd, "shape", "container", "none", ("cylinder", "box", "floor", "none"))
    diameter = c.number(kd, "diameter", "container", None, lo=0.0, lo_open=True)
    size = c.vector(kd, "size", "container", None, length=2)
    kline = getattr(kd, "line", None)
    if shape == "cylinder" and diameter is None:
        c.fail("container.diameter", kline, "required for shape cylinder")
    if shape == "box":
        if size is None:
            c.fail("container.size", kline, "required for shape box: [length_x, length_y] in m")
        elif min(size) <= 0:
            c.fail("container.size", c.line(kd, "size", kline), f"lengths must be > 0, got {list(size)}")
    cmat = material_name(kd, "material", "container", None, required=shape != "none")
    container = Container(shape=shape, diameter=diameter, size=size, material=cmat)

    # grains
    gd = c.mapping(top.get("grains"), "grains", c.line(top, "grains", None),
                   ("material", "file", "inline", "count", "diameters", "weights"))
    gline = c.line(top, "grains", None)
    gmat = material_name(gd, "material", "grains", None)
    gfile = c.string(gd, "file", "grains", None)
    inline = None
    if gd is not None and "inline" in gd:
        inline = gd["inline"]
        if not isinstance(inline, list):
            c.fail("grains.inline", c.line(gd, "inline", gline), f"must be a list of grains, got {_kind(inline)}")
            inline = None
    count = c.number(gd, "count", "grains", None, integer=True, lo=1)
    diameters = weights = None
    if gd is not None and "count" in gd:
        diameters = _positive_list(c, gd, "diameters", "grains", (0.001,), strict=True)
        weights = _positive_list(c, gd, "weights", "grains", tuple(1.0 for _ in diameters or ()), strict=False)
        if diameters and weights and len(weights) != len(diameters):
            c.fail("grains.weights", c.line(gd, "weights", gline),
                   f"needs one weight per diameter ({len(diameters)}), got {len(weights)}")
        elif weights is not None and sum(weights) <= 0:
            c.fail("grains.weights", c.line(gd, "weights", gline), "must not all be zero")
        if gmat is None:
            c.fail("grains.material", gline, "a generated bed needs grains.material")
    sources = [k for k in ("file", "inline", "count") if gd is not None and k in gd]
    if gd is not None and not sources:
        c.fail("grains", gline, "give grains.file, grains.inline or grains.count (a generated bed)")
    if len(sources) > 1:
        c.fail("grains", gline, f"give one of grains.file, grains.inline or grains.count, not {' and '.join(sources)}")
    inline_grains = None
    if inline is not None:
        rows = []
        for k, g in enumerate(inline):
            path = f"grains.inline[{k}]"
            line = c.line(inline, k, gline)
            gdd = c.mapping(g, path, line, ("position", "radius", "material", "velocity", "angular_velocity"),
                            required=("position", "radius"))
            if gdd is None:
                continue
            rows.append({
                "position": c.vector(gdd, "position", path, (0.0, 0.0, 0.0)),
                "radius": c.number(gdd, "radius", path, 1.0, lo=0.0, lo_open=True),
                "material": material_name(gdd, "material", path, gmat),
                "velocity": c.vector(gdd, "velocity", path, (0.0, 0.0, 0.0)),
                "angular_velocity": c.vector(gdd, "angular_velocity", path, (0.0, 0.0, 0.0)),
            })
            if rows[-1]["material"] is None:
                c.fail(f"{path}.material", line, "no material: set it here or in grains.material")
        inline_grains = tuple(rows)
    grains = GrainSource(material=gmat, file=gfile, inline=inline_grains, count=count, diameters=diameters,
                         weights=weights)
    if count is not None and shape not in ("cylinder", "box"):
        c.fail("container.shape", c.line(kd, "shape", kline) if kd else gline,
               f"a generated bed (grains.count) needs a cylinder or box container, not {shape}")
    if gfile is not None:
        c.lines.setdefault("grains.file", c.line(gd, "file", gline))

    # solver options
    sd = c.mapping(top.get("solver"), "solver", c.line(top, "solver", None),
                   tuple(f.name for f in dataclasses.fields(SolverOptions)))
    solver = SolverOptions(
        skin=c.number(sd, "skin", "solver", None, lo=0.0, lo_open=True, allow_none=True),
        reorder_every=c.number(sd, "reorder_every", "solver", 20, integer=True, lo=0),
        block_steps=c.number(sd, "block_steps", "solver", 200, integer=True, lo=1),
        max_overlap_ratio=c.number(sd, "max_overlap_ratio", "solver", 0.5, lo=0.0, hi=1.0, lo_open=True),
        max_speed=c.number(sd, "max_speed", "solver", 100.0, lo=0.0, lo_open=True),
        pair_list=c.choice(sd, "pair_list", "solver", "auto", ("auto", "full", "half")),
        slot_layout=c.choice(sd, "slot_layout", "solver", "auto", ("auto", "row", "column")),
        contact_positions=c.choice(sd, "contact_positions", "solver", "compensated", ("compensated", "rounded")),
    )

    # stages
    stages = []
    st_raw = top.get("stages", [])
    sline = c.line(top, "stages", None)
    if not isinstance(st_raw, list) or not st_raw:
        c.fail("stages", sline, "must be a non-empty list of stages, e.g. [- run: {time: 0.01}]")
        st_raw = []
    for k, item in enumerate(st_raw):
        line = c.line(st_raw, k, sline)
        if not isinstance(item, dict) or len(item) != 1:
            c.fail(f"stages[{k}]", line, f"must be one stage, a mapping with one key ({', '.join(STAGE_KINDS)})")
            continue
        (kind, body), = item.items()
        path = f"stages[{k}].{kind}"
        if kind not in STAGE_KINDS:
            hint = difflib.get_close_matches(kind, list(STAGE_KINDS), n=1)
            extra = f"; did you mean '{hint[0]}'?" if hint else ""
            c.fail(f"stages[{k}]", line, f"unknown stage '{kind}'{extra} (known: {', '.join(STAGE_KINDS)})")
            continue
        cls = STAGE_KINDS[kind]
        bd = c.mapping(body, path, line, tuple(f.name for f in dataclasses.fields(cls)))
        if kind == "run":
            before = len(c.problems)
            t = c.number(bd, "time", path, None, lo=0.0, lo_open=True)
            n = c.number(bd, "steps", path, None, integer=True, lo=1)
            if len(c.problems) == before and (t is None) == (n is None):
                c.fail(path, line, "give exactly one of time (s) or steps")
            stages.append(StageRun(time=t, steps=n))
        elif kind == "settle":
            stages.append(StageSettle(
                max_time=c.number(bd, "max_time", path, 1.0, lo=0.0, lo_open=True),
                kinetic_energy_per_grain=c.number(bd, "kinetic_energy_per_grain", path, 1e-10, lo=0.0, lo_open=True),
                check_every=c.number(bd, "check_every", path, 0.005, lo=0.0, lo_open=True),
                friction=c.number(bd, "friction", path, None, lo=0.0, allow_none=True),
                rolling_friction=c.number(bd, "rolling_friction", path, None, lo=0.0, allow_none=True),
            ))
        elif kind == "trim":
            stages.append(StageTrim(cell=c.number(bd, "cell", path, None, lo=0.0, lo_open=True, allow_none=True),
                                    wall_margin=c.number(bd, "wall_margin", path, None, lo=0.0, allow_none=True)))
        elif kind == "relax":
            stages.append(StageRelax(time=c.number(bd, "time", path, 0.02, lo=0.0, lo_open=True)))
        else:
            stages.append(_impact(c, bd, path, line, material_name))

    _check_stage_order(c, stages, st_raw, sline, generated=count is not None, container=container)

    od = c.mapping(top.get("output"), "output", c.line(top, "output", None),
                   ("directory", "snapshot_every", "observables_every", "checkpoint_every", "projectile_every", "vtk"))
    output = Output(
        directory=c.string(od, "directory", "output", f"runs/{name}"),
        snapshot_every=c.number(od, "snapshot_every", "output", 0.0, lo=0.0),
        observables_every=c.number(od, "observables_every", "output", 100, integer=True, lo=1),
        checkpoint_every=c.number(od, "checkpoint_every", "output", 600.0, lo=0.0),
        projectile_every=c.number(od, "projectile_every", "output", 1, integer=True, lo=1),
        vtk=c.boolean(od, "vtk", "output", True),
    )

    if c.problems:
        raise ConfigError(c.problems)
    return Scene(
        name=name, device=device, precision=precision, seed=seed, gravity=gravity, time_step=time_step,
        materials=materials, interactions=tuple(interactions), contact=contact, container=container,
        grains=grains, solver=solver, stages=tuple(stages), output=output, base_dir=str(base_dir),
        source=source, lines=dict(c.lines),
    )


# --------------------------------------------------------------------------------------------
# overrides and loading


def apply_override(raw, assignment: str):
    """Apply one ``--set KEY=VALUE`` to a raw tree in place (see the module docstring for stages)."""
    if "=" not in assignment:
        raise ConfigError([("--set", f"expected KEY=VALUE, got {assignment!r}")])
    key, text = assignment.split("=", 1)
    value = parse_scalar(text)
    parts = [p for p in key.strip().split(".") if p]
    if not parts:
        raise ConfigError([("--set", f"empty key in {assignment!r}")])
    node = raw
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        where = ".".join(parts[: depth + 1])
        if isinstance(node, list):
            idx = _list_index(node, part, where, parts, depth)
            if last:
                node[idx] = value
                return
            node = node[idx]
            # a stage is a one-key mapping: `stages.<kind>` already selected its body
            if isinstance(node, dict) and len(node) == 1 and part.split("#")[0] in node:
                node = node[part.split("#")[0]]
            continue
        if not isinstance(node, dict):
            raise ConfigError([("--set", f"{where}: cannot set a key inside {_kind(node)}")])
        if last:
            node[part] = value
            return
        if part not in node or node[part] is None:
            node[part] = LineDict()
        node = node[part]


def _list_index(node, part, where, parts, depth):
    if re.fullmatch(r"\d+", part):
        idx = int(part)
        if idx >= len(node):
            raise ConfigError([("--set", f"{where}: index {idx} is out of range (the list has {len(node)} items)")])
        item = node[idx]
        # stages.<index>.<key> addresses the stage body directly
        if isinstance(item, dict) and len(item) == 1 and depth + 1 < len(parts):
            (kind,) = item
            if parts[depth + 1] != kind:
                parts.insert(depth + 1, kind)
        return idx
    kind, _, nth = part.partition("#")
    matches = [i for i, item in enumerate(node) if isinstance(item, dict) and kind in item and len(item) == 1]
    if not matches:
        raise ConfigError([("--set", f"{where}: no stage of kind '{kind}'")])
    if nth:
        k = int(nth) - 1 if nth.isdigit() else -1
        if not 0 <= k < len(matches):
            raise ConfigError([("--set", f"{where}: there are {len(matches)} stages of kind '{kind}'")])
        return matches[k]
    if len(matches) > 1:
        raise ConfigError([("--set", f"{where}: {len(matches)} stages of kind '{kind}'; use {kind}#1, {kind}#2, …")])
    return matches[0]


def _check_stage_order(c, stages, raw, line, *, generated, container):
    """Stage order and geometry that no single key shows: one impact per scene; a generated bed (a loose lattice
    column) must fall first (settle or run); the projectile must fit in the container."""
    kinds = [st.kind for st in stages]
    if len(stages) != len(raw):
        return  # a malformed stage was reported already
    impacts = [k for k, kind in enumerate(kinds) if kind == "impact"]
    if len(impacts) > 1:
        k = impacts[1]
        c.fail(f"stages[{k}]", c.line(raw, k, line), "only one impact stage per scene (one projectile); run the next "
               "impact as its own scene on the bed: grains: {file: …/checkpoint.h5}")
    if generated and kinds and kinds[0] not in ("settle", "run"):
        c.fail("stages[0]", c.line(raw, 0, line), f"a generated bed is a loose column of grains: the first stage must "
               f"be settle (or run), not {kinds[0]}")
    width = container.diameter if container.shape == "cylinder" else (
        min(container.size) if container.shape == "box" and container.size else None)
    for k in impacts:
        p = stages[k].projectile
        d = p.diameter
        if width is not None and d >= width:
            c.fail(f"stages[{k}].impact.projectile.diameter", c.line(raw, k, line),
                   f"{d:g} m does not fit in the container ({width:g} m wide)")
        elif _outside(container, p.position, 0.5 * d):
            c.fail(f"stages[{k}].impact.projectile.position", c.line(raw, k, line),
                   f"a {d:g} m projectile at (x, y) = ({p.position[0]:g}, {p.position[1]:g}) m does not fit in the "
                   f"container")


def _outside(container, xy, radius) -> bool:
    """Whether a sphere of ``radius`` [m] centred above (x, y) [m] crosses the container's side walls."""
    x, y = xy
    if container.shape == "cylinder" and container.diameter:
        return math.hypot(x, y) + radius > 0.5 * container.diameter
    if container.shape == "box" and container.size:
        return abs(x) + radius > 0.5 * container.size[0] or abs(y) + radius > 0.5 * container.size[1]
    return False


def load_scene(path, overrides=()) -> Scene:
    """Read, override and validate a scene file. Raises ConfigError with file and line."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError([(str(path), "scene file not found")])
    raw = load_yaml(p.read_text(), str(path))
    if raw is None:
        raw = LineDict(line=1)
    for assignment in overrides:
        apply_override(raw, assignment)
    return validate(raw, source=str(path), base_dir=str(p.parent))


def load_scene_text(text: str, overrides=(), source="<scene>", base_dir=".") -> Scene:
    """As :func:`load_scene`, from YAML text."""
    raw = load_yaml(text, source)
    for assignment in overrides:
        apply_override(raw, assignment)
    return validate(raw, source=source, base_dir=base_dir)


def scene_to_dict(scene: Scene, **resolved) -> dict:
    """The fully resolved scene as plain data (written to scene.yaml and /parameters).

    ``resolved`` fills values the model derived (e.g. ``time_step`` in s, ``skin`` in m, the ``pair_list`` and
    ``slot_layout`` that ``auto`` chose on the device).
    """
    def plain(obj):
        if dataclasses.is_dataclass(obj):
            return {f.name: plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
        if isinstance(obj, dict):
            return {k: plain(v) for k, v in obj.items()}
        if isinstance(obj, (list, tuple)):
            return [plain(v) for v in obj]
        return obj

    out = {
        "name": scene.name, "device": scene.device, "precision": scene.precision, "seed": scene.seed,
        "gravity": list(scene.gravity),
        "time_step": scene.time_step.seconds if scene.time_step.seconds is not None
        else {"rayleigh_fraction": scene.time_step.rayleigh_fraction},
        "materials": {k: {f: v for f, v in plain(m).items() if f != "name"} for k, m in scene.materials.items()},
        "interactions": [plain(i) for i in scene.interactions],
        "contact": plain(scene.contact),
        "container": {k: v for k, v in plain(scene.container).items() if v is not None},
        "grains": {k: v for k, v in plain(scene.grains).items() if v is not None},
        "solver": plain(scene.solver),
        "stages": [{s.kind: _stage_dict(s, plain)} for s in scene.stages],
        "output": plain(scene.output),
    }
    for key, value in resolved.items():
        if key == "time_step_seconds":
            out["time_step"] = value
        elif key in ("skin", "pair_list", "slot_layout"):
            out["solver"][key] = value
        elif key == "device":
            out["device"] = value
    return out


def _stage_dict(stage, plain) -> dict:
    """A stage body as the validator reads it back (the projectile's spin as a vector or {ratio, axis})."""
    body = {k: v for k, v in plain(stage).items() if v is not None}
    if stage.kind == "impact":
        p = stage.projectile
        proj = {"material": p.material, "diameter": p.diameter, "drop_height": p.drop_height,
                "position": list(p.position)}
        proj["spin"] = list(p.spin) if p.spin_ratio is None else {"ratio": p.spin_ratio, "axis": list(p.spin_axis)}
        body["projectile"] = proj
    return body


def dump_yaml(data) -> str:
    """YAML text of plain data (floats written so that YAML 1.2 reads them back as floats)."""
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
