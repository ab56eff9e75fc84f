"""The resolved scene: a validated scene written back out as plain YAML (``scene.yaml``, ``/parameters``).

Every default is filled in and the values ``auto`` resolved to on the device are recorded, so the written
scene, read back, runs the same way (checkpoints and ``--resume`` rely on it).
"""

from __future__ import annotations

import dataclasses

import yaml

from .scene import Scene


def scene_to_dict(scene: Scene, **resolved) -> dict:
    """The fully resolved scene as plain data (written to scene.yaml and /parameters).

    ``resolved`` fills values the model derived (e.g. ``time_step`` in s, ``skin`` in m, the ``pair_list`` and
    ``slot_layout`` and ``body_contacts`` that ``auto`` chose on the device).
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
        elif key in ("skin", "pair_list", "slot_layout", "body_contacts"):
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

