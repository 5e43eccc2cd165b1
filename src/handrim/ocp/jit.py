"""Optional just-in-time compilation of small CasADi functions, cached on disk.

The per-interval functions of :mod:`handrim.ocp.structured` (the interval's constraints, their
Jacobian, the cost gradient and the Hessian of the Lagrangian) are evaluated for every mesh
interval at every IPOPT iteration; interpreted by CasADi's SX virtual machine they dominate the
solve time. :func:`compile_function` generates C code for one function (``ca.CodeGenerator``),
compiles it into a shared library with the system's C compiler and loads it with
``ca.external``. The library is cached:

* **key** — SHA-256 of the generated C code together with the compiler's identity
  (``cc --version``), the flags and the CasADi version, so a changed model, formulation,
  parameter value or toolchain gives a new library and an unchanged one is reused;
* **directory** — ``jit_cache_dir`` of the solver settings, else ``$HANDRIM_JIT_CACHE``, else
  ``$XDG_CACHE_HOME/handrim/jit`` (``~/.cache/handrim/jit``): a per-user, per-machine cache of
  build artefacts, outside ``results/`` (which holds results, not binaries) and shared by every
  checkout, scratch copy, test run and Snakemake job of the user, so the one-off compile is paid
  once per machine and model rather than once per results folder;
* **concurrency** — two processes (e.g. Snakemake jobs) that need the same library at the same
  time are safe: each compiles into a uniquely named temporary file in the cache directory and
  moves it into place with an atomic ``os.replace``, so a reader only ever opens a complete
  library; an advisory lock (``fcntl.flock``, where available) makes the second process wait for
  the first one's result instead of compiling the same code again.

The mode is the solver setting ``jit`` (``auto``/``true``/``false``), or ``$HANDRIM_JIT`` when set.
No compiler, a compile error or an unwritable cache is never an error: the function stays
interpreted and the reason is logged (a user with only Python and pip has no gcc).

Numerics. The generated code performs the virtual machine's operations in the same order, and
it is compiled with ``-ffp-contract=off`` (no fused multiply-adds) and without ``-ffast-math``,
so compiled and interpreted evaluations agree bit for bit (tested); solutions are identical
with and without JIT.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca

log = logging.getLogger(__name__)

#: compiler flags: -O1 (about 2× quicker to compile than -O2/-O3 for this straight-line code, and
#: as fast to run); no contraction of a*b+c into fma, so the results are the interpreter's
FLAGS = ("-O1", "-fPIC", "-shared", "-ffp-contract=off", "-fno-fast-math")
MODES = ("auto", "true", "false")


def parse_mode(value) -> str:
    """``auto``, ``true`` or ``false`` from a config value (booleans and yes/no/on/off/1/0 too)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    text = str(value).strip().lower()
    if text in ("auto",):
        return "auto"
    if text in ("true", "yes", "on", "1"):
        return "true"
    if text in ("false", "no", "off", "0", "none", ""):
        return "false"
    raise ValueError(f"jit must be auto, true or false, not {value!r}")


def effective_mode(configured) -> str:
    """The configured mode, unless ``$HANDRIM_JIT`` (auto/true/false) overrides it — e.g.
    ``HANDRIM_JIT=false`` for an interpreted run without editing the config (results are the same)."""
    env = os.environ.get("HANDRIM_JIT")
    return parse_mode(env if env not in (None, "") else configured)


def default_cache_dir() -> Path:
    env = os.environ.get("HANDRIM_JIT_CACHE")
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "handrim" / "jit"


@dataclass
class Compiler:
    path: str
    identity: str  # first line of ``cc --version``: part of the cache key


_compiler_lock = threading.Lock()
_compiler: dict[str, Compiler | None] = {}


def find_compiler() -> Compiler | None:
    """The C compiler (``$CC``, else gcc, else cc) if it works, else ``None`` (looked up once)."""
    with _compiler_lock:
        if "cc" in _compiler:
            return _compiler["cc"]
        found = None
        candidates = [os.environ.get("CC")] if os.environ.get("CC") else []
        for name in candidates + ["gcc", "cc"]:
            path = shutil.which(name)
            if not path:
                continue
            try:
                out = subprocess.run([path, "--version"], capture_output=True, text=True, timeout=30)
            except (OSError, subprocess.SubprocessError):
                continue
            if out.returncode == 0:
                found = Compiler(path, (out.stdout.splitlines() or [path])[0].strip())
                break
        _compiler["cc"] = found
        return found


@dataclass
class JitStats:
    """What JIT did in this process: compiles (misses), cache hits, fallbacks, compile time."""

    compiled: int = 0
    cache_hits: int = 0
    fallbacks: int = 0
    compile_s: float = 0.0  # time spent in the C compiler (and waiting for another process's)
    load_s: float = 0.0  # code generation, hashing and loading of cached libraries
    messages: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {
            "compiled": self.compiled,
            "cache_hits": self.cache_hits,
            "fallbacks": self.fallbacks,
            "compile_s": self.compile_s,
            "load_s": self.load_s,
        }


STATS = JitStats()
_loaded: dict[str, ca.Function] = {}


def reset_stats() -> None:
    global STATS
    STATS = JitStats()


def _fallback(reason: str, level=logging.WARNING) -> None:
    STATS.fallbacks += 1
    if reason not in STATS.messages:
        STATS.messages.append(reason)
        log.log(level, "JIT: %s; the function stays interpreted (same results, slower)", reason)


@contextlib.contextmanager
def _file_lock(path: Path):
    """Advisory exclusive lock (waits); a no-op where ``fcntl`` or locking is unavailable."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        yield
        return
    try:
        handle = open(path, "a+")
    except OSError:
        yield
        return
    try:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX)
        except OSError:
            pass
        yield
    finally:
        handle.close()  # releases the lock


def library_key(code: str, compiler: Compiler) -> str:
    h = hashlib.sha256()
    for part in (code, compiler.identity, " ".join(FLAGS), ca.__version__, sys.platform):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()[:32]


def _library_path(name: str, source: str, derivatives: bool, compiler: Compiler, folder: Path) -> Path:
    tag = " with derivatives" if derivatives else ""
    return folder / f"{name}_{library_key(source + tag, compiler)}.so"


def cached_library(
    name: str, source_key: str, mode: str = "auto", cache_dir: str | Path | None = None
) -> ca.Function | None:
    """The compiled function ``name`` that :func:`compile_function` built for ``source_key``, if
    its library is in the cache (or already loaded); ``None`` otherwise (or when ``mode`` is
    ``false`` or no compiler is found: the key includes the compiler's identity).

    For a caller that would otherwise rebuild the symbolic function only to look its library up
    (the transcription's interval functions: deserialising them is a third of a warm-cache
    build). The source key determines the function, so the library is that function."""
    if parse_mode(mode) == "false":
        return None
    compiler = find_compiler()
    if compiler is None:
        return None
    t0 = time.perf_counter()
    folder = Path(cache_dir).expanduser() if cache_dir else default_cache_dir()
    lib = _library_path(name, f"source {source_key}", False, compiler, folder)
    if str(lib) not in _loaded:
        if not lib.is_file():
            return None
        try:
            _loaded[str(lib)] = ca.external(name, str(lib))
        except RuntimeError as exc:
            log.warning("JIT: loading %s failed (%s); building the function again", lib, exc)
            return None
    STATS.cache_hits += 1
    STATS.load_s += time.perf_counter() - t0
    return _loaded[str(lib)]


def compile_function(
    fn: ca.Function,
    mode: str = "auto",
    cache_dir: str | Path | None = None,
    source_key: str | None = None,
    derivatives: bool = False,
) -> ca.Function:
    """``fn`` compiled (from the cache if possible), or ``fn`` itself when ``mode`` is ``false``
    or compilation is not possible (logged; see the module docstring).

    ``source_key``: a digest that determines ``fn`` completely (e.g. the NLP cache's problem key
    and the function's name); the library is then looked up by it, without generating the C code
    first (which costs about as much as loading the library), and the code is generated only to
    build a missing library. ``derivatives``: also compile ``fn``'s Jacobian and first forward
    derivative into the library (``ca.external`` finds them by name), for a caller that
    differentiates the function (an integrator's DAE)."""
    mode = parse_mode(mode)
    if mode == "false":
        return fn
    compiler = find_compiler()
    if compiler is None:
        _fallback("no C compiler found (gcc/cc, or $CC)", logging.INFO if mode == "auto" else logging.WARNING)
        return fn
    t0 = time.perf_counter()
    name = fn.name()
    code: str | None = None

    def generated() -> str:
        gen = ca.CodeGenerator(f"{name}.c", {"with_header": False})
        gen.add(fn)
        if derivatives:
            gen.add(fn.jacobian())
            gen.add(fn.forward(1))
        return gen.dump()

    if source_key is None:
        code = generated()
    folder = Path(cache_dir).expanduser() if cache_dir else default_cache_dir()
    lib = _library_path(name, code if source_key is None else f"source {source_key}", derivatives, compiler, folder)
    if str(lib) in _loaded:
        STATS.cache_hits += 1
        STATS.load_s += time.perf_counter() - t0
        return _loaded[str(lib)]
    if not lib.is_file():
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            _fallback(f"cache directory {folder} not usable ({exc})")
            return fn
        tc = time.perf_counter()
        with _file_lock(lib.with_suffix(".lock")):
            if not lib.is_file():  # nobody else built it while we waited for the lock
                err = _build(code if code is not None else generated(), compiler, folder, lib, name)
                if err:
                    _fallback(err)
                    return fn
                STATS.compiled += 1
                log.info("JIT: compiled %s in %.1f s -> %s", name, time.perf_counter() - tc, lib)
        STATS.compile_s += time.perf_counter() - tc
    else:
        STATS.cache_hits += 1
    try:
        out = ca.external(name, str(lib))
    except RuntimeError as exc:
        _fallback(f"loading {lib} failed ({exc})")
        return fn
    if not _same_signature(fn, out):
        _fallback(f"{lib} does not match {name}'s signature")
        return fn
    _loaded[str(lib)] = out
    STATS.load_s += time.perf_counter() - t0
    return out


def _build(code: str, compiler: Compiler, folder: Path, lib: Path, name: str) -> str | None:
    """Compile ``code`` into ``lib`` (temp file + atomic rename); an error message or None."""
    try:
        fd, tmp_c = tempfile.mkstemp(prefix=f".{name}_", suffix=".c", dir=folder)
        with os.fdopen(fd, "w") as handle:
            handle.write(code)
        fd, tmp_so = tempfile.mkstemp(prefix=f".{name}_", suffix=".so.tmp", dir=folder)
        os.close(fd)
    except OSError as exc:
        return f"cache directory {folder} not writable ({exc})"
    try:
        cmd = [compiler.path, *FLAGS, tmp_c, "-o", tmp_so, "-lm"]
        try:
            run = subprocess.run(cmd, capture_output=True, text=True, timeout=1800)
        except (OSError, subprocess.SubprocessError) as exc:
            return f"running {compiler.path} failed ({exc})"
        if run.returncode != 0:
            return f"{compiler.path} failed on {name} (exit {run.returncode}): {run.stderr.strip()[:500]}"
        os.chmod(tmp_so, 0o755)
        os.replace(tmp_so, lib)  # atomic: readers see no library or a complete one
        return None
    finally:
        for path in (tmp_c, tmp_so):
            with contextlib.suppress(OSError):
                os.unlink(path)


def _same_signature(fn: ca.Function, out: ca.Function) -> bool:
    return (
        out.n_in() == fn.n_in()
        and out.n_out() == fn.n_out()
        and all(out.sparsity_in(i) == fn.sparsity_in(i) for i in range(fn.n_in()))
        and all(out.sparsity_out(i) == fn.sparsity_out(i) for i in range(fn.n_out()))
    )
