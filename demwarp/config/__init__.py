"""Scene files: YAML → validated, frozen dataclasses (docs/design.md §6).

Loading runs in two passes: the YAML is read with line numbers and the YAML 1.2 float rule (stock PyYAML reads
``1e-6`` as a string; :mod:`~demwarp.config.yaml12`), ``--set`` overrides are applied to the raw tree
(:mod:`~demwarp.config.overrides`), and then every key is checked for structure and meaning
(:mod:`~demwarp.config.validate`). All problems are collected; each names its dotted key and, where known, the
file line. Unknown keys get a "did you mean". The dataclasses of :mod:`~demwarp.config.scene` hold every default;
:mod:`~demwarp.config.resolved` writes a scene back out.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError
from .overrides import apply_override
from .resolved import dump_yaml, scene_to_dict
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
    StageImpact,
    StageRelax,
    StageRun,
    StageSettle,
    StageTrim,
    TimeStep,
)
from .validate import validate
from .yaml12 import LineDict, LineList, load_yaml, parse_scalar

__all__ = [
    "PRECISIONS", "STAGE_KINDS", "ContactOptions", "Container", "GrainSource", "Interaction", "LineDict", "LineList",
    "Material", "Output", "ProjectileSpec", "Scene", "SolverOptions", "StageImpact", "StageRelax", "StageRun",
    "StageSettle", "StageTrim", "TimeStep", "apply_override", "dump_yaml", "load_scene", "load_scene_text",
    "load_yaml", "parse_scalar", "scene_to_dict", "validate",
]


def load_scene(path, overrides=()) -> Scene:
    """Read, override and validate a scene file. Raises ConfigError with file and line."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError([(str(path), "scene file not found")])
    try:
        text = p.read_bytes().decode("utf-8-sig")  # (a UTF-8 byte-order mark is accepted)
    except UnicodeDecodeError as exc:
        raise ConfigError([(str(path), f"not UTF-8 text (byte {exc.start}): a scene file is YAML text")]) from None
    except OSError as exc:
        raise ConfigError([(str(path), f"cannot read the scene file: {exc.strerror or exc}")]) from None
    raw = load_yaml(text, str(path))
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

