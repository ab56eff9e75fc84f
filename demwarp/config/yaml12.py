"""YAML 1.2 with line numbers: the reader of scene and sweep files.

Stock PyYAML follows YAML 1.1, which reads ``1e-6`` as a string, ``1_000`` as an int and ``on``/``yes`` as
booleans. This loader is PyYAML's ``SafeLoader`` (no object is ever constructed from a tag) with the YAML 1.2
core schema's float, int and bool rules, and containers that remember the line of every key and item, so that a
problem found later can name its file line.
"""

from __future__ import annotations

import math
import re

import yaml

from ..errors import ConfigError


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
    re.VERBOSE,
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
        raise ConfigError([(source, f"YAML error: {str(exc)[:200]}")]) from None
    except RecursionError:
        raise ConfigError([(source, "YAML nested too deeply to read")]) from None


def parse_scalar(text: str):
    """Parse a ``--set`` value as a YAML 1.2 scalar or list (``1e-6`` is a float, ``[1, 2]`` a list)."""
    value = load_yaml(text, "--set")
    return value

