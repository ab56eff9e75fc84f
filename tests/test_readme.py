"""The README as a user's guide that holds: every Python block runs here as written, from a folder laid out as the
repository; a shell block the suite does not run says why in a comment before it; the scene example validates;
the README stays under 25 kB; and each figure is stated once, in docs/figures.md."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
FIGURES = (ROOT / "docs" / "figures.md").read_text()
COUNT = re.compile(r"\b\d+ passed\b")
DURATION = re.compile(r"\b\d+(?:\.\d+)?\s?(?:s|min|minutes)\b")
SCENES = sorted(p.name for p in (ROOT / "scenarios").glob("*.yaml") if not p.name.endswith("_base.yaml"))
#: a fenced block, with the reason the suite does not run it where one is given just before it
FENCE = re.compile(r"(?:<!-- not run: (?P<why>[^>]*) -->\n)?```(?P<lang>\w*)\n(?P<body>.*?)```", re.DOTALL)


def _blocks():
    return [(m["lang"], m["body"], m["why"]) for m in FENCE.finditer(README)]


def _table_rows():
    return [x for x in FIGURES.splitlines() if x.startswith("| ")]


def test_the_readme_is_a_guide_of_at_most_25_kb():
    assert len(README.encode()) <= 25_000
    assert "docs/design.md" in README[:2000]  # (the architecture, linked near the top)


def test_every_code_block_runs_here_or_says_why():
    """Python blocks run (below); shell blocks give the reason and the test that covers them; a block without a
    language is the command line's synopsis; YAML is the scene example (validated below)."""
    kinds = [lang for lang, _, _ in _blocks()]
    assert kinds.count("python") >= 3 and "yaml" in kinds, kinds
    for lang, body, why in _blocks():
        assert lang in ("python", "bash", "yaml", ""), lang
        if lang == "bash":
            assert why, f"a shell block without '<!-- not run: why -->' before it:\n{body}"
        if lang == "":
            assert body.lstrip().startswith("demwarp "), body


def test_the_scene_example_validates():
    from demwarp.config import load_scene_text

    (body,) = [b for lang, b, _ in _blocks() if lang == "yaml"]
    scene = load_scene_text(body, source="README.md")
    assert [s.kind for s in scene.stages] == ["settle", "trim", "relax", "impact", "run"]


@pytest.fixture(scope="module")
def repository_folder(tmp_path_factory, pipeline_run):
    """A folder laid out as the repository after its default scene ran: scenarios/ and runs/impact-small (the
    small pipeline run of conftest, standing in for the default scene's)."""
    root = tmp_path_factory.mktemp("readme")
    shutil.copytree(ROOT / "scenarios", root / "scenarios")
    shutil.copytree(pipeline_run, root / "runs" / "impact-small")
    return root


@pytest.mark.parametrize("k", range(sum(lang == "python" and not why for lang, _, why in _blocks())))
def test_readme_python_block_runs_as_written(repository_folder, k):
    body = [b for lang, b, why in _blocks() if lang == "python" and not why][k]
    env = {key: v for key, v in os.environ.items() if not key.startswith("DEMWARP_")}
    env.update(MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, "-c", body], cwd=repository_folder, env=env, capture_output=True,
                          text=True, check=False, timeout=900)
    assert done.returncode == 0, f"{body}\n{done.stderr[-3000:]}"


def test_the_test_count_is_stated_once():
    """`N passed` appears only in the figures table of docs/figures.md, once per row (the CPU suite, the CUDA half)."""
    rows = _table_rows()
    everywhere = [(p.name, x) for p in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
                  for x in p.read_text().splitlines() if COUNT.search(x)]
    assert everywhere and all(x in rows for _, x in everywhere), everywhere
    assert all(len(COUNT.findall(x)) == 1 for _, x in everywhere)
    assert sum("the test suite" in x for _, x in everywhere) == 1


def test_each_scenes_run_time_is_stated_once():
    """A shipped scene's run time is in one line of the figures (its table row), and no scene header quotes one."""
    assert "impact.yaml" in SCENES and "bed_small.yaml" in SCENES
    for name in SCENES:
        lines = [x for p in (README, FIGURES) for x in p.splitlines() if f"scenarios/{name}" in x and DURATION.search(x)]
        assert len(lines) <= 1, (name, lines)
        assert all(x in _table_rows() for x in lines), (name, lines)
        header = [x for x in (ROOT / "scenarios" / name).read_text().splitlines() if x.startswith("#")]
        assert not [x for x in header if re.search(r"run time:? (?:about|~)|\bminutes?\b|CPU cores?\b", x)
                    and DURATION.search(x)], (name, header)
