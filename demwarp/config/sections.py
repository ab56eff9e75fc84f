"""One reader per section of a scene file: raw YAML mapping in, its frozen dataclass out.

Each reader takes the :class:`~demwarp.config.checker.Checker` and the raw top-level mapping, records problems on
the checker (the validator raises them all together) and takes every default from the dataclasses of
:mod:`demwarp.config.scene`.
"""

from __future__ import annotations

import difflib
import math
import re

from .checker import kind_of, short
from .scene import (
    PRECISIONS,
    STAGE_KINDS,
    ContactOptions,
    Container,
    GrainSource,
    Interaction,
    Material,
    Output,
    ProjectileSpec,
    Scene,
    SolverOptions,
    StageGlue,
    StageHeap,
    StageImpact,
    StageMoveWall,
    StagePour,
    StageRelax,
    StageRun,
    StageSettle,
    StageTrim,
    TimeStep,
    default,
    field_names,
)

#: the keys of a scene file's top level
TOP_KEYS = ("name", "device", "precision", "seed", "gravity", "time_step", "materials", "interactions",
            "contact", "container", "grains", "solver", "stages", "output")


def read_header(c, top) -> dict:
    """name, device, precision, seed, gravity and time step (the scalars of the top level)."""
    device = c.string(top, "device", "", default(Scene, "device"))
    if not re.fullmatch(r"auto|cpu|cuda(:\d+)?", device):
        c.fail("device", c.line(top, "device", None), f"must be auto, cpu, cuda or cuda:N, got {device!r}")
    return {
        "name": c.string(top, "name", "", default(Scene, "name")),
        "device": device,
        "precision": c.choice(top, "precision", "", default(Scene, "precision"), PRECISIONS),
        "seed": c.number(top, "seed", "", default(Scene, "seed"), integer=True, lo=0),
        "gravity": c.vector(top, "gravity", "", default(Scene, "gravity")),
        "time_step": read_time_step(c, top),
    }


def read_time_step(c, top) -> TimeStep:
    """``time_step``: seconds, or ``{rayleigh_fraction: f}`` (the default)."""
    fraction = default(TimeStep, "rayleigh_fraction")
    raw = top.get("time_step", {"rayleigh_fraction": fraction})
    if isinstance(raw, dict):
        c.mapping(raw, "time_step", c.line(top, "time_step", None), ("rayleigh_fraction",),
                  required=("rayleigh_fraction",))
        return TimeStep(rayleigh_fraction=c.number(raw, "rayleigh_fraction", "time_step", fraction, lo=0.0,
                                                   lo_open=True))
    return TimeStep(seconds=c.number(top, "time_step", "", 1e-6, lo=0.0, lo_open=True), rayleigh_fraction=None)


class MaterialNames:
    """Reads material names of the other sections against the materials defined (a "did you mean" for others)."""

    def __init__(self, c, materials: dict, raw):
        self.c, self.materials, self.raw = c, materials, raw

    def known(self, name) -> bool:
        """Whether ``name`` is defined (or the materials section was unreadable: nothing to check against)."""
        return not self.materials or name in self.materials or not isinstance(self.raw, dict) or name in self.raw

    def hint(self, name, listing=False) -> str:
        close = difflib.get_close_matches(name, list(self.materials), n=1)
        if close:
            return f"; did you mean '{close[0]}'?"
        return f"; defined: {', '.join(self.materials)}" if listing else ""

    def __call__(self, d, key, path, default=None, required=False):
        c = self.c
        v = c.string(d, key, path, default)
        if v is None:
            if required:
                c.fail(f"{path}.{key}", getattr(d, "line", None), "required key is missing")
            return None
        if not self.known(v):
            c.fail(f"{path}.{key}", c.line(d, key, None), f"unknown material '{v}'{self.hint(v, listing=True)}")
        return v


def read_materials(c, top):
    """``materials``: name → {youngs_modulus [Pa], poisson_ratio, density [kg/m³]}; returns (materials, names)."""
    materials = {}
    raw = c.mapping(top.get("materials"), "materials", c.line(top, "materials", None), None)
    if isinstance(raw, dict):
        if not raw:
            c.fail("materials", c.line(top, "materials", None), "needs at least one material")
        keys = ("youngs_modulus", "poisson_ratio", "density")
        for name, m in raw.items():
            path = f"materials.{name}"
            md = c.mapping(m, path, c.line(raw, name, None), keys, required=keys)
            if md is None:
                continue
            materials[name] = Material(
                name=name,
                youngs_modulus=c.number(md, "youngs_modulus", path, 1.0, lo=0.0, lo_open=True),
                poisson_ratio=c.number(md, "poisson_ratio", path, 0.3, lo=0.0, hi=0.5, hi_open=True),
                density=c.number(md, "density", path, 1.0, lo=0.0, lo_open=True),
            )
    return materials, MaterialNames(c, materials, raw)


def read_interactions(c, top, names: MaterialNames) -> tuple:
    """``interactions``: a list of material pairs with restitution, friction and rolling friction."""
    out = []
    raw = top.get("interactions", [])
    iline = c.line(top, "interactions", None)
    if "interactions" not in top:
        c.fail("interactions", iline, "required key is missing (a list of material pairs: "
                                      "- {between: [a, b], restitution: …, friction: …, rolling_friction: …})")
    elif not isinstance(raw, list):
        c.fail("interactions", iline, f"must be a list of pairs, got {kind_of(raw)}")
        raw = []
    seen = {}
    for k, item in enumerate(raw):
        path = f"interactions[{k}]"
        line = c.line(raw, k, iline)
        d = c.mapping(item, path, line, field_names(Interaction), required=("between", "restitution"))
        if d is None:
            continue
        between = _pair(c, d, path, line, names, seen, k)
        out.append(Interaction(
            between=tuple(between) if between else ("?", "?"),
            restitution=c.number(d, "restitution", path, 0.5, lo=0.05, hi=1.0, lo_open=True),
            friction=c.number(d, "friction", path, default(Interaction, "friction"), lo=0.0),
            rolling_friction=c.number(d, "rolling_friction", path, default(Interaction, "rolling_friction"), lo=0.0),
        ))
    return tuple(out)


def _pair(c, d, path, line, names, seen, k):
    """The ``between`` of one interaction: two known material names, not given before."""
    between = d.get("between")
    where = c.line(d, "between", line)
    if not (isinstance(between, list) and len(between) == 2 and all(isinstance(b, str) for b in between)):
        c.fail(f"{path}.between", where, f"must be a list of two material names, got {short(between)}")
        return None
    for b in between:
        if not names.known(b):
            c.fail(f"{path}.between", where, f"unknown material '{b}'{names.hint(b)}")
    key = tuple(sorted(between))
    if key in seen:
        c.fail(f"{path}.between", where, f"pair {key[0]}-{key[1]} is already given in interactions[{seen[key]}]")
    seen[key] = k
    return between


def read_contact(c, top) -> ContactOptions:
    """``contact``: the contact law's options (LIGGGHTS 3.8 defaults)."""
    cd = c.mapping(top.get("contact"), "contact", c.line(top, "contact", None), field_names(ContactOptions))
    d = lambda name: default(ContactOptions, name)
    return ContactOptions(
        rolling_model=c.choice(cd, "rolling_model", "contact", d("rolling_model"), ("epsd2", "cdt", "none")),
        limit_force=c.boolean(cd, "limit_force", "contact", d("limit_force")),
        tangential_damping=c.boolean(cd, "tangential_damping", "contact", d("tangential_damping")),
        friction_cap=c.choice(cd, "friction_cap", "contact", d("friction_cap"), ("spring", "total")),
        pair_history=c.choice(cd, "pair_history", "contact", d("pair_history"),
                              ("zero_at_separation", "keep_until_rebuild")),
        torsion=c.choice(cd, "torsion", "contact", d("torsion"), ("free", "resisted")),
    )


def read_container(c, top, names: MaterialNames) -> Container:
    """``container``: cylinder (diameter), box (size [lx, ly]), floor or none, of a material."""
    kd = c.mapping(top.get("container"), "container", c.line(top, "container", None), field_names(Container))
    shape = c.choice(kd, "shape", "container", default(Container, "shape"), ("cylinder", "box", "floor", "none"))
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
    material = names(kd, "material", "container", None, required=shape != "none")
    height = c.number(kd, "height", "container", None, lo=0.0, lo_open=True, allow_none=True)
    bottom = c.number(kd, "bottom", "container", default(Container, "bottom"), lo=0.0)
    if height is not None and shape != "cylinder":
        c.fail("container.height", c.line(kd, "height", kline), f"only a cylinder has a height (shape is {shape})")
    if bottom and height is None:
        c.fail("container.bottom", c.line(kd, "bottom", kline), "a bottom above the floor needs a height (a finite "
               "cylinder)")
    return Container(shape=shape, diameter=diameter, size=size, material=material, height=height, bottom=bottom)


def read_grains(c, top, names: MaterialNames, container: Container) -> GrainSource:
    """``grains``: a file, an inline list, or a generated bed (count, diameters, weights)."""
    gline = c.line(top, "grains", None)
    gd = c.mapping(top.get("grains"), "grains", gline, ("material", "file", "inline", "count", "diameters", "weights"))
    material = names(gd, "material", "grains", None)
    file = c.string(gd, "file", "grains", None)
    count = c.number(gd, "count", "grains", None, integer=True, lo=1)
    diameters = weights = None
    if gd is not None and "count" in gd:
        diameters, weights = _size_distribution(c, gd, gline)
        if material is None:
            c.fail("grains.material", gline, "a generated bed needs grains.material")
    sources = [k for k in ("file", "inline", "count") if gd is not None and k in gd]
    if gd is not None and not sources:
        c.fail("grains", gline, "give grains.file, grains.inline or grains.count (a generated bed)")
    if len(sources) > 1:
        c.fail("grains", gline, f"give one of grains.file, grains.inline or grains.count, not {' and '.join(sources)}")
    inline = _inline_grains(c, gd, gline, names, material)
    if count is not None and container.shape not in ("cylinder", "box"):
        kd = top.get("container")
        c.fail("container.shape", c.line(kd, "shape", getattr(kd, "line", None)) if kd else gline,
               f"a generated bed (grains.count) needs a cylinder or box container, not {container.shape}")
    if file is not None:
        c.lines.setdefault("grains.file", c.line(gd, "file", gline))
    return GrainSource(material=material, file=file, inline=inline, count=count, diameters=diameters,
                       weights=weights)


def _size_distribution(c, gd, gline):
    """``diameters`` [m] and their ``weights`` (default equal) of a generated bed."""
    diameters = c.positive_list(gd, "diameters", "grains", (0.001,), strict=True)
    weights = c.positive_list(gd, "weights", "grains", tuple(1.0 for _ in diameters or ()), strict=False)
    if diameters and weights and len(weights) != len(diameters):
        c.fail("grains.weights", c.line(gd, "weights", gline),
               f"needs one weight per diameter ({len(diameters)}), got {len(weights)}")
    elif weights is not None and sum(weights) <= 0:
        c.fail("grains.weights", c.line(gd, "weights", gline), "must not all be zero")
    return diameters, weights


def _inline_grains(c, gd, gline, names, material):
    """``grains.inline``: a list of {position, radius[, material, velocity, angular_velocity]}, or None."""
    if gd is None or "inline" not in gd:
        return None
    inline = gd["inline"]
    if not isinstance(inline, list):
        c.fail("grains.inline", c.line(gd, "inline", gline), f"must be a list of grains, got {kind_of(inline)}")
        return None
    rows = []
    for k, g in enumerate(inline):
        path = f"grains.inline[{k}]"
        line = c.line(inline, k, gline)
        d = c.mapping(g, path, line, ("position", "radius", "material", "velocity", "angular_velocity"),
                      required=("position", "radius"))
        if d is None:
            continue
        rows.append({
            "position": c.vector(d, "position", path, (0.0, 0.0, 0.0)),
            "radius": c.number(d, "radius", path, 1.0, lo=0.0, lo_open=True),
            "material": names(d, "material", path, material),
            "velocity": c.vector(d, "velocity", path, (0.0, 0.0, 0.0)),
            "angular_velocity": c.vector(d, "angular_velocity", path, (0.0, 0.0, 0.0)),
        })
        if rows[-1]["material"] is None:
            c.fail(f"{path}.material", line, "no material: set it here or in grains.material")
    return tuple(rows)


def read_solver(c, top) -> SolverOptions:
    """``solver``: the numerics (skin, reordering, step blocks, instability limits, list and slot layouts)."""
    sd = c.mapping(top.get("solver"), "solver", c.line(top, "solver", None), field_names(SolverOptions))
    d = lambda name: default(SolverOptions, name)
    return SolverOptions(
        skin=c.number(sd, "skin", "solver", d("skin"), lo=0.0, lo_open=True, allow_none=True),
        reorder_every=c.number(sd, "reorder_every", "solver", d("reorder_every"), integer=True, lo=0),
        block_steps=c.number(sd, "block_steps", "solver", d("block_steps"), integer=True, lo=1),
        max_overlap_ratio=c.number(sd, "max_overlap_ratio", "solver", d("max_overlap_ratio"), lo=0.0, hi=1.0,
                                   lo_open=True),
        max_speed=c.number(sd, "max_speed", "solver", d("max_speed"), lo=0.0, lo_open=True),
        pair_list=c.choice(sd, "pair_list", "solver", d("pair_list"), ("auto", "full", "half")),
        slot_layout=c.choice(sd, "slot_layout", "solver", d("slot_layout"), ("auto", "row", "column", "compact")),
        contact_positions=c.choice(sd, "contact_positions", "solver", d("contact_positions"),
                                   ("compensated", "rounded")),
        body_contacts=c.choice(sd, "body_contacts", "solver", d("body_contacts"), ("auto", "inline", "apart")),
    )


def read_stages(c, top, names: MaterialNames):
    """``stages``: a list of one-key mappings (run, settle, trim, relax, impact); returns (stages, the raw list,
    its line)."""
    stages = []
    raw = top.get("stages", [])
    sline = c.line(top, "stages", None)
    if not isinstance(raw, list) or not raw:
        c.fail("stages", sline, "must be a non-empty list of stages, e.g. [- run: {time: 0.01}]")
        raw = []
    for k, item in enumerate(raw):
        line = c.line(raw, k, sline)
        if not isinstance(item, dict) or len(item) != 1:
            c.fail(f"stages[{k}]", line, f"must be one stage, a mapping with one key ({', '.join(STAGE_KINDS)})")
            continue
        (kind, body), = item.items()
        if kind not in STAGE_KINDS:
            hint = difflib.get_close_matches(kind, list(STAGE_KINDS), n=1)
            extra = f"; did you mean '{hint[0]}'?" if hint else ""
            c.fail(f"stages[{k}]", line, f"unknown stage '{kind}'{extra} (known: {', '.join(STAGE_KINDS)})")
            continue
        path = f"stages[{k}].{kind}"
        bd = c.mapping(body, path, line, field_names(STAGE_KINDS[kind]))
        stages.append(STAGE_READERS[kind](c, bd, path, line, names))
    return stages, raw, sline


def _run(c, bd, path, line, names) -> StageRun:
    before = len(c.problems)
    t = c.number(bd, "time", path, None, lo=0.0, lo_open=True)
    n = c.number(bd, "steps", path, None, integer=True, lo=1)
    if len(c.problems) == before and (t is None) == (n is None):
        c.fail(path, line, "give exactly one of time (s) or steps")
    return StageRun(time=t, steps=n)


def _settle(c, bd, path, line, names) -> StageSettle:
    d = lambda name: default(StageSettle, name)
    return StageSettle(
        max_time=c.number(bd, "max_time", path, d("max_time"), lo=0.0, lo_open=True),
        kinetic_energy_per_grain=c.number(bd, "kinetic_energy_per_grain", path, d("kinetic_energy_per_grain"),
                                          lo=0.0, lo_open=True),
        check_every=c.number(bd, "check_every", path, d("check_every"), lo=0.0, lo_open=True),
        friction=c.number(bd, "friction", path, d("friction"), lo=0.0, allow_none=True),
        rolling_friction=c.number(bd, "rolling_friction", path, d("rolling_friction"), lo=0.0, allow_none=True),
        energy=c.choice(bd, "energy", path, d("energy"), ("total", "translational")),
    )


def _trim(c, bd, path, line, names) -> StageTrim:
    return StageTrim(cell=c.number(bd, "cell", path, default(StageTrim, "cell"), lo=0.0, lo_open=True,
                                   allow_none=True),
                     wall_margin=c.number(bd, "wall_margin", path, default(StageTrim, "wall_margin"), lo=0.0,
                                          allow_none=True))


def _relax(c, bd, path, line, names) -> StageRelax:
    return StageRelax(time=c.number(bd, "time", path, default(StageRelax, "time"), lo=0.0, lo_open=True))


def _impact(c, bd, path, line, names) -> StageImpact:
    d = lambda name: default(StageImpact, name)
    return StageImpact(
        projectile=_projectile(c, bd, path, line, names),
        duration=c.number(bd, "duration", path, d("duration"), lo=0.0, lo_open=True),
        rest_speed=c.number(bd, "rest_speed", path, d("rest_speed"), lo=0.0, lo_open=True),
        rest_time=c.number(bd, "rest_time", path, d("rest_time"), lo=0.0),
    )


def _projectile(c, bd, path, line, names) -> ProjectileSpec:
    """The ``projectile`` of an impact: material, diameter, drop height, spin (a vector or {ratio, axis}), and
    the impact point."""
    ppath = f"{path}.projectile"
    pline = c.line(bd, "projectile", line) if bd is not None else line
    pd = c.mapping((bd or {}).get("projectile"), ppath, pline, ("material", "diameter", "drop_height", "spin",
                                                                "position"),
                   required=("material", "diameter", "drop_height"))
    d = lambda name: default(ProjectileSpec, name)
    spin, ratio, axis = d("spin"), d("spin_ratio"), d("spin_axis")
    if pd is not None and isinstance(pd.get("spin"), dict):
        sd = c.mapping(pd["spin"], f"{ppath}.spin", c.line(pd, "spin", pline), ("ratio", "axis"), required=("ratio",))
        ratio = c.number(sd, "ratio", f"{ppath}.spin", 0.0, lo=0.0)
        axis = c.vector(sd, "axis", f"{ppath}.spin", d("spin_axis"))
        norm = math.sqrt(sum(a * a for a in axis))
        if norm == 0:
            c.fail(f"{ppath}.spin.axis", c.line(sd, "axis", pline), "must not be zero")
        else:
            axis = tuple(a / norm for a in axis)
    elif pd is not None:
        spin = c.vector(pd, "spin", ppath, d("spin"))
    return ProjectileSpec(
        material=names(pd, "material", ppath, None, required=pd is not None) if pd is not None else "?",
        diameter=c.number(pd, "diameter", ppath, 0.01, lo=0.0, lo_open=True),
        drop_height=c.number(pd, "drop_height", ppath, 0.1, lo=0.0),
        spin=spin, spin_ratio=ratio, spin_axis=axis,
        position=c.vector(pd, "position", ppath, d("position"), length=2),
    )


def _move_wall(c, bd, path, line, names) -> StageMoveWall:
    d = lambda name: default(StageMoveWall, name)
    stage = StageMoveWall(wall=c.string(bd, "wall", path, d("wall")),
                          velocity=c.vector(bd, "velocity", path, d("velocity")),
                          time=c.number(bd, "time", path, d("time"), lo=0.0),
                          remove=c.boolean(bd, "remove", path, d("remove")))
    if any(stage.velocity) and stage.time <= 0:
        c.fail(f"{path}.time", line, "a moving wall needs a time > 0 (s) to move")
    if not any(stage.velocity) and not stage.remove:
        c.fail(path, line, "give a velocity (m/s) and a time, or remove: true")
    return stage


def _glue(c, bd, path, line, names) -> StageGlue:
    below = c.number(bd, "below", path, None, lo=0.0, lo_open=True, allow_none=True)
    above = c.number(bd, "above", path, None, lo=0.0, allow_none=True)
    marked = c.boolean(bd, "marked", path, False)
    if (below is not None) + (above is not None) + marked != 1:
        c.fail(path, line, "give one of below or above (the height, m, below or above which the grains' centres are "
               "glued) or marked: true (the grains file's glued column)")
    return StageGlue(below=below, above=above, marked=marked)


def _pour(c, bd, path, line, names) -> StagePour:
    d = lambda name: default(StagePour, name)
    return StagePour(above=c.number(bd, "above", path, d("above"), lo=0.0),
                     rate=c.number(bd, "rate", path, d("rate"), lo=0.0, lo_open=True),
                     time=c.number(bd, "time", path, d("time"), lo=0.0, lo_open=True),
                     velocity=c.vector(bd, "velocity", path, d("velocity")))


def _heap(c, bd, path, line, names) -> StageHeap:
    d = lambda name: default(StageHeap, name)
    stage = StageHeap(sectors=c.number(bd, "sectors", path, d("sectors"), integer=True, lo=2),
                      low=c.number(bd, "low", path, d("low"), lo=0.0),
                      high=c.number(bd, "high", path, d("high"), lo=0.0),
                      cell=c.number(bd, "cell", path, d("cell"), lo=0.0, lo_open=True, allow_none=True))
    if not 0 <= stage.low < stage.high <= 1:
        c.fail(path, line, f"needs 0 <= low < high <= 1 (fractions of the heap's height), got {stage.low}, {stage.high}")
    return stage


STAGE_READERS = {"run": _run, "settle": _settle, "trim": _trim, "relax": _relax, "impact": _impact,
                 "move_wall": _move_wall, "glue": _glue, "pour": _pour, "heap": _heap}


def read_output(c, top, name: str) -> Output:
    """``output``: the directory (default ``runs/<name>``) and what is written how often."""
    od = c.mapping(top.get("output"), "output", c.line(top, "output", None), field_names(Output))
    d = lambda key: default(Output, key)
    return Output(
        directory=c.string(od, "directory", "output", d("directory") or f"runs/{name}"),  # (None: runs/<name>)
        snapshot_every=c.number(od, "snapshot_every", "output", d("snapshot_every"), lo=0.0),
        observables_every=c.number(od, "observables_every", "output", d("observables_every"), integer=True, lo=1),
        checkpoint_every=c.number(od, "checkpoint_every", "output", d("checkpoint_every"), lo=0.0),
        projectile_every=c.number(od, "projectile_every", "output", d("projectile_every"), integer=True, lo=1),
        vtk=c.boolean(od, "vtk", "output", d("vtk")),
        author=c.string(od, "author", "output", d("author")),
    )
