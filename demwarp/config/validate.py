"""Validation: a raw YAML tree in, a :class:`~demwarp.config.scene.Scene` out, or every problem at once.

Two passes: each section is read on its own (structure, types and ranges: :mod:`demwarp.config.sections`), then
the checks that need several sections together (stage order, the projectile against the container).
"""

from __future__ import annotations

import math

from ..errors import ConfigError
from . import sections
from .checker import Checker
from .scene import Scene


def validate(raw, source="<scene>", base_dir=".") -> Scene:
    """Validate a raw YAML tree into a :class:`Scene`; raises ConfigError listing every problem."""
    c = Checker(source)
    top = c.mapping(raw, "", 1, sections.TOP_KEYS, required=("materials", "stages"))
    if top is None:
        raise ConfigError(c.problems)
    header = sections.read_header(c, top)
    materials, names = sections.read_materials(c, top)
    interactions = sections.read_interactions(c, top, names)
    contact = sections.read_contact(c, top)
    container = sections.read_container(c, top, names)
    grains = sections.read_grains(c, top, names, container)
    solver = sections.read_solver(c, top)
    stages, raw_stages, stages_line = sections.read_stages(c, top, names)
    check_stages(c, stages, raw_stages, stages_line, generated=grains.count is not None, container=container)
    output = sections.read_output(c, top, header["name"])
    if c.problems:
        raise ConfigError(c.problems)
    return Scene(**header, materials=materials, interactions=interactions, contact=contact, container=container,
                 grains=grains, solver=solver, stages=tuple(stages), output=output, base_dir=str(base_dir),
                 source=source, lines=dict(c.lines))


def check_stages(c, stages, raw, line, *, generated, container):
    """Stage order and geometry that no single key shows: one impact per scene; a generated bed (a loose lattice
    column) must fall first (settle or run; a glue may hold some first); a moved wall must be the container's; the
    projectile must fit in the container."""
    kinds = [st.kind for st in stages]
    if len(stages) != len(raw):
        return  # a malformed stage was reported already
    impacts = [k for k, kind in enumerate(kinds) if kind == "impact"]
    if len(impacts) > 1:
        k = impacts[1]
        c.fail(f"stages[{k}]", c.line(raw, k, line), "only one impact stage per scene (one projectile); run the next "
               "impact as its own scene on the bed: grains: {file: …/checkpoint.h5}")
    if generated and kinds and kinds[0] not in ("settle", "run", "glue"):
        c.fail("stages[0]", c.line(raw, 0, line), f"a generated bed is a loose column of grains: the first stage must "
               f"be settle (or run, or a glue that holds some), not {kinds[0]}")
    walls = WALL_NAMES[container.shape]
    for k, st in enumerate(stages):
        if st.kind == "move_wall" and st.wall not in walls:
            c.fail(f"stages[{k}].move_wall.wall", c.line(raw, k, line),
                   f"no wall '{st.wall}' in a {container.shape} container (its walls: {', '.join(walls) or 'none'})")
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


#: the walls of each container shape, by name (demwarp.core.model.container_walls builds them)
WALL_NAMES = {"none": (), "floor": ("floor",), "cylinder": ("floor", "cylinder"),
              "box": ("floor", "x_min", "x_max", "y_min", "y_max")}


def _outside(container, xy, radius) -> bool:
    """Whether a sphere of ``radius`` [m] centred above (x, y) [m] crosses the container's side walls."""
    x, y = xy
    if container.shape == "cylinder" and container.diameter:
        return math.hypot(x, y) + radius > 0.5 * container.diameter
    if container.shape == "box" and container.size:
        return abs(x) + radius > 0.5 * container.size[0] or abs(y) + radius > 0.5 * container.size[1]
    return False

