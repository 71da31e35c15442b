"""Where the technique and target folders are, for a checkout and a wheel alike.

pyproject.toml maps the top-level ``techniques/`` and ``targets/`` folders onto the packages
``shadergen.techniques`` and ``shadergen.targets``, so one importlib.resources lookup serves an
editable install and an installed wheel, and the Python inside a folder imports as
``shadergen.techniques.<name>.<module>``.
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path


def techniques_root() -> Path:
    return Path(str(resources.files("shadergen.techniques")))


def targets_root() -> Path:
    return Path(str(resources.files("shadergen.targets")))


def subfolders(root: Path) -> list[Path]:
    """Sorted data folders (skipping __pycache__ and the like) for deterministic iteration."""
    return sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(("_", ".")))


def import_folder_modules(package: str, root: Path, module: str) -> list[str]:
    """Import ``<package>.<folder>.<module>`` for every data folder of `root` holding
    ``<module>.py`` (a technique's reference or inputs, a target's runner); the names."""
    import importlib
    found = []
    for folder in subfolders(root):
        if (folder / f"{module}.py").is_file():
            importlib.import_module(f"{package}.{folder.name}.{module}")
            found.append(folder.name)
    return found
