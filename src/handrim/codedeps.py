"""Which of handrim's source files a piece of the pipeline depends on, derived from its imports.

Snakemake reruns a job when its rule's own script changes, not when a module that script imports
does. The workflow therefore gives every rule a ``code`` parameter: a digest of the source files
of the import closure of the rule's entry module (:func:`code_digest`). Editing a module reruns
exactly the jobs whose entry modules import it, directly or through others, and Snakemake's reason
names the changed parameter — while the job's log lists its data files only.

The closure is computed from the source text with :mod:`ast` (every ``import`` and ``from …
import`` of a ``handrim`` module, at any depth, including imports inside functions, which the
package uses to keep heavy dependencies out of light code paths), so nothing is imported while
Snakemake parses the workflow. Standard library only.
"""

from __future__ import annotations

import ast
import hashlib
from functools import cache
from pathlib import Path

#: the ``src/handrim`` folder this module belongs to
PACKAGE_DIR = Path(__file__).resolve().parent
PACKAGE = PACKAGE_DIR.name


def module_file(module: str, package_dir: Path = PACKAGE_DIR) -> Path | None:
    """The source file of ``handrim.x.y`` (module or package ``__init__``), or None."""
    parts = module.split(".")
    if parts[0] != PACKAGE:
        return None
    base = package_dir.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _module_name(path: Path, package_dir: Path) -> str:
    rel = path.relative_to(package_dir).with_suffix("")
    parts = [PACKAGE, *rel.parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def direct_imports(path: Path, package_dir: Path = PACKAGE_DIR) -> set[str]:
    """The handrim modules a source file imports (anywhere in the file)."""
    st = Path(path).stat()
    return set(_direct_imports(Path(path), package_dir, st.st_mtime_ns, st.st_size))


@cache
def _direct_imports(path: Path, package_dir: Path, _mtime_ns: int, _size: int) -> frozenset[str]:
    # one parse per file and version: the workflow asks for ~20 closures that share most modules
    # (parsing each file once per closure cost every Snakemake start 4.5 s)
    name = _module_name(path, package_dir)
    is_package = path.name == "__init__.py"
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_package else name.split(".")[:-1]
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            out.add(target)
            out.update(f"{target}.{a.name}" for a in node.names)  # `from pkg import module`
    found = set()
    for mod in out:
        if mod.split(".")[0] == PACKAGE and module_file(mod, package_dir) is not None:
            found.add(mod)
            # importing a.b.c runs a/__init__ and a/b/__init__ first
            parts = mod.split(".")
            for i in range(1, len(parts)):
                parent = ".".join(parts[:i])
                if module_file(parent, package_dir) is not None:
                    found.add(parent)
    found.discard(name)
    return frozenset(found)


def script_imports(path: Path, package_dir: Path = PACKAGE_DIR) -> set[str]:
    """The handrim modules a file outside the package (a rule's ``script:``) imports, absolutely."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(Path(path).read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            names = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
        else:
            continue
        out.update(m for m in names if m.split(".")[0] == PACKAGE and module_file(m, package_dir) is not None)
    return out


@cache
def import_closure(module: str, package_dir: Path = PACKAGE_DIR, exclude: tuple[str, ...] = ()) -> tuple[Path, ...]:
    """Source files of ``module`` and of every handrim module it imports, transitively (sorted).

    Modules in ``exclude`` are neither included nor followed: a stage imports its plotting module
    only on the command line's PDF path, and a solve rule must not rerun when a figure changes."""
    start = module_file(module, package_dir)
    if start is None:
        raise ValueError(f"{module} is not a module of {package_dir}")
    seen: dict[str, Path] = {module: start}
    parts = module.split(".")
    for i in range(1, len(parts)):  # the entry module's own packages run first
        parent = ".".join(parts[:i])
        if (f := module_file(parent, package_dir)) is not None:
            seen.setdefault(parent, f)
    todo = list(seen)
    while todo:
        for dep in direct_imports(seen[todo.pop()], package_dir):
            if dep not in seen and dep not in exclude:
                seen[dep] = module_file(dep, package_dir)  # type: ignore[assignment]
                todo.append(dep)
    return tuple(sorted(seen.values()))


def _digest(files, package_dir: Path) -> str:
    h = hashlib.sha256()
    for f in sorted(set(files)):
        h.update(f.relative_to(package_dir).as_posix().encode())
        h.update(b"\0")
        h.update(f.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:16]


@cache
def code_digest(*modules: str, package_dir: Path = PACKAGE_DIR, exclude: tuple[str, ...] = ()) -> str:
    """SHA-256 (first 16 hex digits) of the import closures of ``modules``: relative paths and
    contents, so a rename and an edit both change it."""
    return _digest([f for m in modules for f in import_closure(m, package_dir, exclude)], package_dir)


def script_closure(script: Path, package_dir: Path = PACKAGE_DIR, exclude: tuple[str, ...] = ()) -> tuple[Path, ...]:
    """Package source files a rule's script runs: the closures of the modules it imports."""
    mods = sorted(script_imports(script, package_dir) - set(exclude))
    return tuple(sorted({f for m in mods for f in import_closure(m, package_dir, tuple(exclude))}))


def script_digest(script: Path, package_dir: Path = PACKAGE_DIR, exclude: tuple[str, ...] = ()) -> str:
    """The digest a rule gives as its ``code`` parameter: its script's package closure (the script
    itself is Snakemake's own code trigger)."""
    return _digest(script_closure(script, package_dir, tuple(exclude)), package_dir)
