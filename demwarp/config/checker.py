"""The checker that reads a raw YAML tree: typed reads with range checks, one problem line per cause.

Each read names the dotted key and the file line of a problem and returns the default instead, so that the
validator goes on and reports every problem at once.
"""

from __future__ import annotations

import difflib
import math

from .yaml12 import LineDict, LineList

#: the longest value an error message echoes [characters]
ECHO_LIMIT = 80
#: numbers beyond this magnitude are refused as input (a float64 overflows near 1.8e308)
NUMBER_LIMIT = 1e300


def short(v) -> str:
    """``repr(v)``, cut to :data:`ECHO_LIMIT` characters (a message never echoes a whole file)."""
    text = repr(v)
    return text if len(text) <= ECHO_LIMIT else text[: ECHO_LIMIT - 3] + "..."


def kind_of(v) -> str:
    """A value's kind in words, for messages ("a mapping", "a list", "a string", ...)."""
    if v is None:
        return "nothing"
    return {dict: "a mapping", LineDict: "a mapping", list: "a list", LineList: "a list", str: "a string",
            bool: "a boolean", int: "an integer", float: "a number"}.get(type(v), type(v).__name__)


class Checker:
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
            self.fail(path, line, f"must be a mapping, got {kind_of(value)}")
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
        if integer and isinstance(v, float) and math.isfinite(v) and v.is_integer() and abs(v) <= NUMBER_LIMIT:
            v = int(v)  # (1e6 grains is a whole number written as a float)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or (integer and not isinstance(v, int)):
            want = "an integer" if integer else "a number"
            self.fail(sub, line, f"must be {want}, got {kind_of(v)} {short(v)}")
            return default
        if abs(v) > NUMBER_LIMIT:
            self.fail(sub, line, f"is too large ({short(v)})")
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
            self.fail(sub, self.line(d, key, None), f"must be one of {', '.join(choices)}, got {short(v)}{extra}")
            return default
        return v

    def boolean(self, d, key, path, default):
        sub = f"{path}.{key}" if path else key
        if d is None or key not in d:
            return default
        v = d[key]
        if not isinstance(v, bool):
            self.fail(sub, self.line(d, key, None), f"must be true or false, got {short(v)}")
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
            self.fail(sub, self.line(d, key, None), f"must be a string, got {kind_of(v)} {short(v)}")
            return default
        return v

    def vector(self, d, key, path, default, length=3):
        sub = f"{path}.{key}" if path else key
        if d is None or key not in d:
            return default
        v = d[key]
        line = self.line(d, key, None)
        ok = isinstance(v, list) and len(v) == length and all(
            isinstance(c, (int, float)) and not isinstance(c, bool) and abs(c) <= NUMBER_LIMIT and math.isfinite(c)
            for c in v
        )
        if not ok:
            self.fail(sub, line, f"must be a list of {length} finite numbers, got {short(v)}")
            return default
        return tuple(float(c) for c in v)

    def positive_list(self, d, key, path, default, *, strict):
        """A non-empty list of numbers, each > 0 (``strict``) or ≥ 0; None (and a problem) when ``strict`` and
        missing or when malformed."""
        sub = f"{path}.{key}"
        if key not in d:
            if strict:
                self.fail(sub, getattr(d, "line", None), "required key is missing")
                return None
            return default
        v = d[key]
        ok = isinstance(v, list) and v and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and abs(x) <= NUMBER_LIMIT and math.isfinite(x)
            and (x > 0 if strict else x >= 0) for x in v)
        if not ok:
            self.fail(sub, self.line(d, key, None),
                      f"must be a non-empty list of numbers {'> 0' if strict else '≥ 0'}, got {short(v)}")
            return None
        return tuple(float(x) for x in v)
