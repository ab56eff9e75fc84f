"""The architecture's rules (docs/design.md §1, §11), each a test: kernels import only Warp; `import demwarp` stays
light; notebooks use only the public API; no import circle; no module reaches into another's private names; no
file over 500 lines and no function over 80 in demwarp/ or kernels/."""

import ast
import collections
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


#: what users and notebooks import
PUBLIC = {"demwarp", "demwarp.analysis", "demwarp.plot", "demwarp.results", "demwarp.config", "demwarp.core.grains",
          "demwarp.scenario", "demwarp.sweep", "demwarp.errors", "demwarp.api", "demwarp.workspace", "demwarp.view"}


def _modules() -> dict:
    """Every module of the package by dotted name (kernels/ as demwarp.kernels)."""
    mods = {}
    for path in sorted((ROOT / "demwarp").rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        mods[name] = path
    for path in sorted((ROOT / "kernels").glob("*.py")):
        mods["demwarp.kernels" + ("" if path.stem == "__init__" else "." + path.stem)] = path
    return mods


def _imported(name, path, node, mods) -> list:
    """The package modules an import statement of module ``name`` names."""
    if isinstance(node, ast.Import):
        targets = [a.name for a in node.names]
    else:
        if node.level:
            base = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
            base = base[: len(base) - (node.level - 1)]
            target = ".".join(base + ([node.module] if node.module else []))
        else:
            target = node.module or ""
        subs = [f"{target}.{a.name}" for a in node.names if f"{target}.{a.name}" in mods]
        targets = subs if subs and len(subs) == len(node.names) else [target, *subs]
    out = []
    for target in targets:
        while target and target not in mods:
            target = target.rpartition(".")[0]
        if target and target != name:
            out.append(target)
    return out


def test_kernels_import_only_warp():
    """kernels/ imports only warp and its own siblings."""
    for path in sorted((ROOT / "kernels").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                assert all(a.name == "warp" or a.name.startswith("warp.") for a in node.names), path
            elif isinstance(node, ast.ImportFrom):
                assert node.level > 0 or (node.module or "").split(".")[0] == "warp", path


def test_import_demwarp_is_light():
    """`import demwarp` loads no Warp module."""
    code = "import sys, demwarp; assert 'warp' not in sys.modules, 'warp imported'"
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0


def test_notebooks_use_only_the_public_api():
    """The notebooks import demwarp's public modules only, and no private name."""
    for path in sorted((ROOT / "notebooks").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("demwarp"):
                assert node.module in PUBLIC, (path.name, node.module)
                assert not any(a.name.startswith("_") for a in node.names), (path.name, node.module)
            elif isinstance(node, ast.Import):
                for a in node.names:
                    assert not a.name.startswith("demwarp") or a.name in PUBLIC, (path.name, a.name)


def test_no_import_circles():
    """The package's import graph (every import, at module level or inside a function) has no circle."""
    mods = _modules()
    graph = collections.defaultdict(set)
    for name, path in mods.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                graph[name].update(_imported(name, path, node, mods))
    state, stack, circles = {}, [], []

    def visit(u):
        state[u] = 1
        stack.append(u)
        for v in sorted(graph[u]):
            if state.get(v) == 1:
                circles.append(" -> ".join(stack[stack.index(v):] + [v]))
            elif not state.get(v):
                visit(v)
        stack.pop()
        state[u] = 2

    for name in mods:
        if not state.get(name):
            visit(name)
    assert not circles, circles


def test_no_reach_into_private_names():
    """No module imports another's ``_name`` or reads or sets ``obj._name`` of an object other than its own
    (``self``/``cls``)."""
    found = []
    for name, path in _modules().items():
        tree = ast.parse(path.read_text())
        modules = {a.asname or a.name for node in ast.walk(tree) if isinstance(node, ast.Import) for a in node.names}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                found += [(name, a.name) for a in node.names if a.name.startswith("_") and not a.name.startswith("__")]
            if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
                owner = node.value
                # (a library's documented underscore names, such as os._exit, are not another module's fields)
                if not (isinstance(owner, ast.Name) and owner.id in ("self", "cls", *modules)):
                    found.append((name, ast.unparse(node)))
    assert not found, found


def _own_length(node) -> int:
    """A function's lines less those of the functions and classes it defines (a kernel factory is measured by its
    own code; each kernel, ``wp.func`` or struct in it by itself)."""
    nested = sum(c.end_lineno - c.lineno + 1 + len(c.decorator_list) for c in node.body
                 if isinstance(c, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)))
    return node.end_lineno - node.lineno + 1 - nested


@pytest.mark.parametrize("folder,limit_file,limit_function", [("demwarp", 500, 80), ("kernels", 500, 80)])
def test_modules_and_functions_stay_short(folder, limit_file, limit_function):
    """No file in demwarp/ or kernels/ over 500 lines, no function over 80 (in kernels/, a factory without the
    kernels and functions it defines, which are measured each by itself)."""
    long_files, long_functions = [], []
    for path in sorted((ROOT / folder).rglob("*.py")):
        text = path.read_text()
        if len(text.splitlines()) > limit_file:
            long_files.append((path.name, len(text.splitlines())))
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = _own_length(node) if folder == "kernels" else node.end_lineno - node.lineno + 1
                if length > limit_function:
                    long_functions.append((path.name, node.name, length))
    assert not long_files and not long_functions, (long_files, long_functions)


#: the layers above demwarp/io/ (files, the schema), which io must not import
ABOVE_IO = ("demwarp.core", "demwarp.pipeline", "demwarp.scenario", "demwarp.api", "demwarp.sweep", "demwarp.analysis",
            "demwarp.results", "demwarp.kernels")
#: the layers above the physics core (demwarp/core/), which it must not import
ABOVE_CORE = ("demwarp.pipeline", "demwarp.scenario", "demwarp.api", "demwarp.sweep", "demwarp.results",
              "demwarp.plot", "demwarp.view", "demwarp.workspace", "demwarp.gpu_cluster")


def _imports_of(prefix) -> dict:
    mods = _modules()
    return {name: {t for node in ast.walk(ast.parse(path.read_text())) if isinstance(node, (ast.Import, ast.ImportFrom))
                   for t in _imported(name, path, node, mods)}
            for name, path in mods.items() if name == prefix or name.startswith(prefix + ".")}


def test_io_is_a_leaf():
    """demwarp/io/ reads and writes files by the schema: it imports nothing from the physics core, the pipeline or
    the analysis (a checkpoint's data becomes a Simulation in demwarp.core.simulation.restore)."""
    found = [(m, t) for m, targets in _imports_of("demwarp.io").items() for t in targets
             if any(t == a or t.startswith(a + ".") for a in ABOVE_IO)]
    assert not found, found


def test_the_core_sits_below_the_pipeline():
    """demwarp/core/ (the model, state, contacts, solver, the assembly and the scene's grains) imports nothing from
    the pipeline (stages, runner), the command line, the sweeps or the readers above it."""
    found = [(m, t) for m, targets in _imports_of("demwarp.core").items() for t in targets
             if any(t == a or t.startswith(a + ".") for a in ABOVE_CORE)]
    assert not found, found


def test_the_layers_are_folders():
    """The physics core and the pipeline are folders of demwarp/: a newcomer sees the architecture in ``ls``."""
    top = sorted(p.stem for p in (ROOT / "demwarp").glob("*.py"))
    assert {"core", "pipeline", "io", "config", "analysis"} <= {p.name for p in (ROOT / "demwarp").iterdir()}
    assert not {"model", "state", "contacts", "solver", "simulation", "stages", "runner"} & set(top), top


def test_the_model_knows_no_stage():
    """demwarp.core.model builds the static model from the scene's materials, container and solver keys: what stages
    add comes in as StageNeeds (demwarp.pipeline.stages.model_needs), so the model never reads a stage."""
    tree = ast.parse((ROOT / "demwarp" / "core" / "model.py").read_text())
    names = {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    words = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)}
    assert "stages" not in names and not words & {"settle", "impact", "trim", "relax", "run"}


def test_pyproject_lists_every_package():
    """The wheel holds every package: pyproject's list is every folder of demwarp/ with an __init__.py, and kernels."""
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "demwarp").rglob("__init__.py")}
    assert listed == found | {"demwarp.kernels"}, (listed, found)


def _code_strings(tree) -> list:
    """The string constants of a module's code, its docstrings left out."""
    docs = {id(node.body[0].value) for node in ast.walk(tree)
            if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body
            and isinstance(node.body[0], ast.Expr) and isinstance(node.body[0].value, ast.Constant)}
    return [node.value for node in ast.walk(tree)
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs]


def test_io_words_nothing_for_the_command_line():
    """demwarp/io/'s messages name no command-line option: the command line (demwarp.scenario) words its own."""
    import re

    found = [(path.name, s) for path in sorted((ROOT / "demwarp" / "io").rglob("*.py"))
             for s in _code_strings(ast.parse(path.read_text())) if re.search(r"--(resume|overwrite|set|out)\b", s)]
    assert not found, found
