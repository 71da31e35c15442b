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


# Folders of a studio's own techniques (`-I DIR`, api.build(include=...)), searched after the
# built-in root: set by add_technique_roots, once per process. Their folders hold Python (a
# technique's reference and inputs), imported as trusted code, like any build plugin.
_EXTRA_ROOTS: list[Path] = []
USER_PACKAGE = "shadergen_user_techniques"


def extra_technique_roots() -> list[Path]:
    return list(_EXTRA_ROOTS)


def technique_roots() -> list[Path]:
    """The built-in technique folder, then the -I folders, in the order given."""
    return [techniques_root(), *_EXTRA_ROOTS]


def add_technique_roots(paths) -> list[Path]:
    """Add folders of user techniques (each holds technique folders laid out like
    techniques/<name>/): checks them, clears the caches that depend on the roots (the
    catalogue, the template loader), checks the catalogue (a name used twice is an error
    naming both folders) and imports the new folders' reference.py and inputs.py. A missing
    folder, or one without any technique.toml, is an error (exit 2). Returns every extra root."""
    from .errors import fail
    new = []
    for p in paths or ():
        root = Path(p).expanduser().resolve()
        if not root.is_dir():
            raise fail(f"-I {p}: no such folder", code="E-include")
        if not any((f / "technique.toml").is_file() for f in subfolders(root)):
            raise fail(f"-I {p}: no technique folder (<name>/technique.toml) in {root}",
                       hint="an -I folder holds technique folders laid out like techniques/<name>/",
                       code="E-include")
        if root not in _EXTRA_ROOTS and root not in new and root != techniques_root().resolve():
            new.append(root)
    if not new:
        return extra_technique_roots()
    import importlib
    for registry in ("inputs", "reference"):      # the built-in registrations come first
        importlib.import_module(f"{__package__}.{registry}")
    from . import catalog, render
    _EXTRA_ROOTS.extend(new)
    catalog.techniques.cache_clear()
    render._env.cache_clear()
    render._file_and_references.cache_clear()
    render._template_files.cache_clear()
    try:
        found = catalog.techniques()
    except BaseException:
        del _EXTRA_ROOTS[-len(new):]
        catalog.techniques.cache_clear()
        render._env.cache_clear()
        render._file_and_references.cache_clear()
        render._template_files.cache_clear()
        raise
    for t in found.values():
        if t.folder.parent in new:
            for module in ("reference", "inputs"):
                _import_file(t.folder, module)
    return extra_technique_roots()


def _import_file(folder: Path, module: str) -> None:
    """Import folder/<module>.py as shadergen_user_techniques.<folder>.<module>."""
    import importlib.util
    import sys
    path = folder / f"{module}.py"
    name = f"{USER_PACKAGE}.{folder.name}.{module}"
    if not path.is_file() or name in sys.modules:
        return
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    try:
        spec.loader.exec_module(mod)
    except BaseException:
        del sys.modules[name]
        raise
