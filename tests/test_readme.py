"""The README states each figure once: the test suite's count and the shipped scenes' run times live in its
*Current figures* table only (not in another README line, the docs, or a scene file's header), so they cannot
disagree."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
COUNT = re.compile(r"\b\d+ passed\b")
DURATION = re.compile(r"\b\d+(?:\.\d+)?\s?(?:s|min|minutes)\b")
SCENES = sorted(p.name for p in (ROOT / "scenarios").glob("*.yaml") if not p.name.endswith("_base.yaml"))


def _table_rows():
    start = README.index("## Current figures")
    end = README.index("\n## ", start + 1)
    return [x for x in README[start:end].splitlines() if x.startswith("| ")]


def test_the_test_count_is_stated_once():
    """`N passed` appears only in the Current figures table, once per row (the CPU suite, the CUDA half)."""
    rows = _table_rows()
    everywhere = [(p.name, x) for p in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
                  for x in p.read_text().splitlines() if COUNT.search(x)]
    assert everywhere and all(x in rows for _, x in everywhere), everywhere
    assert all(len(COUNT.findall(x)) == 1 for _, x in everywhere)
    assert sum("the test suite" in x for _, x in everywhere) == 1


def test_each_scenes_run_time_is_stated_once():
    """A shipped scene's run time is in one README line (its table row), and no scene header quotes one."""
    assert "impact.yaml" in SCENES and "bed_small.yaml" in SCENES
    for name in SCENES:
        lines = [x for x in README.splitlines() if f"scenarios/{name}" in x and DURATION.search(x)]
        assert len(lines) <= 1, (name, lines)
        assert all(x in _table_rows() for x in lines), (name, lines)
        header = [x for x in (ROOT / "scenarios" / name).read_text().splitlines() if x.startswith("#")]
        assert not [x for x in header if re.search(r"run time:? (?:about|~)|\bminutes?\b|CPU cores?\b", x)
                    and DURATION.search(x)], (name, header)
