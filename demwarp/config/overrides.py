"""``--set KEY=VALUE`` overrides, applied to the raw YAML tree before validation.

Addressing stages: ``stages.<kind>.<key>`` picks the only stage of that kind; when a kind appears more than once
use ``stages.<kind>#<k>.<key>`` (k-th of that kind, from 1) or ``stages.<index>.<key>`` (position in the list,
from 0).
"""

from __future__ import annotations

import re

from ..errors import ConfigError
from .checker import kind_of
from .yaml12 import LineDict, parse_scalar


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
            raise ConfigError([("--set", f"{where}: cannot set a key inside {kind_of(node)}")])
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

