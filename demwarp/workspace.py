"""Where an analysis reads runs and writes figures (the notebooks' ``DEMWARP_RESULTS`` and ``DEMWARP_FIGURES``).

A relative path is taken from the directory the user started in: ``$PWD`` as the shell set it when Jupyter was
started (a notebook's kernel runs in the notebook's own folder, but keeps the server's environment), else the
current directory. So ``DEMWARP_RESULTS=runs/my-sweep jupyter lab notebooks/``, typed in the repository's root,
reads ``<root>/runs/my-sweep`` whatever folder the notebook sits in. Figures go to ``<results>/figures`` unless
``DEMWARP_FIGURES`` says otherwise, never over the repository's committed ones.
"""

from __future__ import annotations

import os
from pathlib import Path


def started_in() -> Path:
    """The directory the user started in: ``$PWD`` where it is set to an existing absolute folder (the shell's,
    inherited through Jupyter by its kernels), else the current directory."""
    pwd = os.environ.get("PWD")
    if pwd and Path(pwd).is_absolute() and Path(pwd).is_dir():
        return Path(pwd)
    return Path.cwd()


def resolve(path) -> Path:
    """``path`` absolute as given, relative from :func:`started_in` (``~`` expanded)."""
    p = Path(os.path.expanduser(str(path)))
    return p if p.is_absolute() else (started_in() / p)


def results_dir(default="runs", env: str = "DEMWARP_RESULTS") -> Path:
    """The folder of runs to analyse: ``$DEMWARP_RESULTS`` (or ``default``), resolved by :func:`resolve`. Raises
    ``FileNotFoundError`` with one line naming the folder, how it was resolved and what to set, if it is missing
    or holds no ``result.h5`` at any depth."""
    given = os.environ.get(env) or str(default)
    where = resolve(given)
    how = f"{env}={given!r}" if os.environ.get(env) else f"the default {given!r} ({env} not set)"
    hint = f"set {env} to a folder of runs (a sweep's runs/ folder), absolute or relative to where you started"
    if not where.is_dir():
        raise FileNotFoundError(f"{where}: no such folder, from {how}, relative to {started_in()}; {hint}")
    if not any(where.glob("**/result.h5")):
        raise FileNotFoundError(f"{where}: no run in it (no result.h5 at any depth), from {how}; {hint}")
    return where


def figures_dir(results: Path, env: str = "DEMWARP_FIGURES") -> Path:
    """Where figures go: ``$DEMWARP_FIGURES`` resolved by :func:`resolve`, else ``<results>/figures``; created."""
    given = os.environ.get(env)
    where = resolve(given) if given else Path(results) / "figures"
    where.mkdir(parents=True, exist_ok=True)
    return where
